#pragma once
// Small helpers of the loopback tests: a unique domain and topic per test (so ctest -j is
// safe), and waiting for discovery with a bound.

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>

namespace coop::dds::test {

/// The running test's full name, e.g. "Suite.Case/3".
inline std::string testName() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return std::string(info->test_suite_name()) + "." + info->name();
}

/// A domain id derived from the test name (10 .. 209). Distinct topics per test make a
/// collision between two tests harmless; distinct domains keep discovery traffic apart.
inline int testDomain() {
  return 10 + static_cast<int>(std::hash<std::string>{}(testName()) % 200);
}

inline std::string testTopic(const std::string& suffix = "") {
  std::string name = "coop_test/" + testName() + suffix;
  for (char& c : name) {
    if (c == '.' || c == '<' || c == '>' || c == ':' || c == ' ' || c == ',') {
      c = '_';
    }
  }
  return name;
}

/// Polls `condition` every millisecond for at most `timeout_s`.
inline bool waitUntil(const std::function<bool()>& condition, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    if (condition()) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return condition();
}

}  // namespace coop::dds::test

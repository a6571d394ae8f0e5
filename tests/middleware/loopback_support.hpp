#pragma once
// Small helpers of the loopback tests: a unique domain and topic per test (so ctest -j is
// safe), participants with fixed ids, and waiting for discovery with a bound.

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <string>
#include <thread>

#include "coop/middleware/participant.hpp"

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

/// A participant with participant id `id`. Fixed ids: a process numbers its participants on,
/// and unicast discovery only probes the first ids, so a long run of tests in one process would
/// otherwise drift out.
inline Participant numberedParticipant(int domain, fdds::DomainParticipantQos qos, int id,
                                       const fdds::DataWriterQos& writer_qos,
                                       const fdds::DataReaderQos& reader_qos) {
  qos.wire_protocol().participant_id = id;
  return Participant(domain, qos, writer_qos, reader_qos);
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

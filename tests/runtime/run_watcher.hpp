// What the tests of faults in a running carry watch it with (test_faults_realtime.cpp,
// test_nodes_lost.cpp): a listener outside the run that follows its steps, and the pid of one
// of its node processes.

#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/runtime.hpp"
#include "coop/runtime/topology.hpp"
#include "node_run.hpp"

namespace coop::fault_test {

inline const std::string kProfiles = std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml";

// A listener outside the run that writes nothing: it watches the simulator's true object to
// know the run is under way. Its participant is not named as a node, so its readers count for
// no node's discovery wait: a reader that did could let a writer's node start before it had
// matched the node's reader it waits for, and in lockstep that reader would lose the run's
// first samples (docs/faults.md, the start of a run). A test of lost nodes watches with this
// one: a live writer of a topic that offers the lease (a Rogue's) would keep its dead node's
// topic alive to the lease rule (state writers "2 matched, 1 alive, 1 not alive").
class RunWatcher {
 public:
  explicit RunWatcher(const NodeRun& run)
      : prefix_(run.prefix),
        participant_(run.domain, profiles(run)),
        started_(participant_.reader<msg::ObjectStateMsgPubSubType>(
            runtime::topicName(prefix_, runtime::TopicKind::kObjectState, 0))) {}

  /// Blocks until the first true object comes (the run is under way); its step, or -1.
  std::int64_t waitForTheRun(double timeout_s) {
    const auto start = Clock::now();
    msg::ObjectStateMsg m;
    while (secondsSince(start) < timeout_s) {
      if (started_.takeNewest(m)) {
        return static_cast<std::int64_t>(m.header().sequence());
      }
      started_.waitForData(0.01);
    }
    return -1;
  }

  /// Blocks until the run has reached `step` (the simulator's true object says so); false
  /// after timeout_s.
  bool waitForStep(std::uint64_t step, double timeout_s) {
    const auto start = Clock::now();
    while (currentStep() < step) {
      if (secondsSince(start) > timeout_s) {
        return false;
      }
      started_.waitForData(0.01);
    }
    return true;
  }

  /// Blocks until the run is under way (within 30 s) and `steps` past its first step (within
  /// timeout_s more); "" then, else what went wrong, for the test's failure.
  std::string waitUntilStepsIn(std::uint64_t steps, double timeout_s) {
    const std::int64_t first = waitForTheRun(30.0);
    if (first < 0) {
      return "the run never started";
    }
    if (!waitForStep(static_cast<std::uint64_t>(first) + steps, timeout_s)) {
      return "the run stopped before step " +
             std::to_string(first + static_cast<std::int64_t>(steps));
    }
    return "";
  }

  /// The run's current step, from the newest true object.
  std::uint64_t currentStep() {
    msg::ObjectStateMsg m;
    if (started_.takeNewest(m)) {
      step_ = m.header().sequence();
    }
    return step_;
  }

 protected:
  // The run's set, with the nodes' liveliness lease in real time: where Fast DDS watches
  // leases, a node's reader matches only writers that offer one.
  static dds::ProfileSelection profiles(const NodeRun& run) {
    dds::ProfileSelection p{kProfiles, run.profile};
    dds::loadProfileSet(p);
    runtime::Options o;
    o.profiles = p;
    o.mode = run.realtime ? runtime::Mode::kRealTime : runtime::Mode::kLockstep;
    dds::ProfileSelection watcher =
        runtime::nodeProfiles(loadScenario(kDecentralized), o, p.identity);
    watcher.run_node = false;  // a listener outside the run: it fills no node's match count
    return watcher;
  }
  std::string prefix_;
  dds::Participant participant_;

 private:
  dds::Reader<msg::ObjectStateMsgPubSubType> started_;
  std::uint64_t step_ = 0;
};

// The node process of this run running `program` (its command line names the run's prefix).
inline pid_t pidOf(const std::string& program, const std::string& prefix) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) {
      continue;
    }
    std::string cmd = readFile((e.path() / "cmdline").string());
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find("/" + program + " ") != std::string::npos &&
        cmd.find(" " + prefix + " ") != std::string::npos) {
      return static_cast<pid_t>(std::stol(pid));
    }
  }
  return -1;
}

}  // namespace coop::fault_test

#include "coop/runtime/handshake.hpp"

#include <cstdio>
#include <mutex>
#include <sstream>
#include <thread>

#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/profiles.hpp"

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;

Clock::time_point after(double seconds) {
  return Clock::now() +
         std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

// Node ids of the ready topic: 0 the recorder, i agent i.
std::string nodeName(std::size_t id) {
  return id == 0 ? "the recorder" : "agent " + std::to_string(id);
}

}  // namespace

dds::ProfileSelection nodeProfiles(const Scenario& s, const Options& o,
                                   const std::string& identity) {
  dds::ProfileSelection p = o.profiles.as(identity);
  p.run_node = true;
  if (o.mode == Mode::kRealTime) {
    p.overrides.liveliness_lease_s = s.realtime.liveliness_lease_s;
    p.overrides.liveliness_assert_period_s = s.realtime.liveliness_assert_period_s;
  }
  return p;
}

double agentSilenceS(const Scenario& s, const Options& o, const dds::Participant& participant) {
  return o.mode == Mode::kRealTime && !participant.leaseFindsDeadWriters()
             ? s.realtime.agent_lost_after_s
             : o.step_timeout_s;
}

void waitForDiscovery(const std::string& node, const Options& o,
                      const dds::Participant& participant, const std::function<bool()>& ready,
                      const std::function<std::string()>& missing) {
  const auto start = Clock::now();
  const auto deadline = after(o.discovery_timeout_s);
  while (!ready()) {
    if (o.stopRequested()) {
      throw RuntimeError(node + ": stopped while waiting for discovery");
    }
    if (const double wait_s = participant.handshakeWaitS(); wait_s > kHandshakeStallS) {
      std::ostringstream m;
      m << node << ": the security handshake with a discovered participant stalled for "
        << static_cast<int>(wait_s) << " s (" << participant.discoveryText() << ")";
      throw HandshakeStalled(m.str());
    }
    if (Clock::now() > deadline) {
      std::ostringstream m;
      m << node << ": discovery incomplete after " << o.discovery_timeout_s << " s: " << missing();
      throw RuntimeError(m.str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // One line per node: what tests/docker/test_compose_netns.py compares between discovery
  // through initial peers and through the discovery server.
  std::fprintf(stderr, "%s: discovery complete after %.3f s\n", node.c_str(),
               std::chrono::duration<double>(Clock::now() - start).count());
}

void announceReady(dds::Writer<msg::RecorderProgressMsgPubSubType>& ready, std::size_t node_id,
                   std::uint64_t scenario_digest, const std::function<bool(double)>& started,
                   const std::string& who, const Options& o) {
  msg::RecorderProgressMsg m;
  m.scenario_digest(scenario_digest);
  const auto deadline = after(o.discovery_timeout_s);
  for (;;) {
    codec::stamp(m.header(), node_id, 0, 0.0, msg::FRAME_WORLD);
    ready.write(m);
    if (started(0.005)) {
      return;
    }
    if (o.stopRequested() || Clock::now() > deadline) {
      throw RuntimeError(who + ": the simulator did not start within " +
                         std::to_string(o.discovery_timeout_s) + " s of discovery");
    }
  }
}

void awaitReady(dds::Reader<msg::RecorderProgressMsgPubSubType>& ready, std::size_t count,
                std::uint64_t scenario_digest, const Options& o) {
  std::vector<bool> heard(count, false);
  std::size_t heard_count = 0;
  msg::RecorderProgressMsg m;
  const auto deadline = after(o.discovery_timeout_s);
  while (heard_count < count) {
    while (ready.take(m) == dds::TakeStatus::kTaken) {
      const std::size_t id = m.header().agent_id();
      if (id < count && m.scenario_digest() != scenario_digest) {
        throw RuntimeError("simulator: " + nodeName(id) + " loaded another scenario (digest " +
                           digestText(m.scenario_digest()) + ", the simulator's " +
                           digestText(scenario_digest) +
                           "): every node must load the same file with the same --set values");
      }
      if (id < count && !heard[id]) {
        heard[id] = true;
        ++heard_count;
      }
    }
    if (Clock::now() > deadline || o.stopRequested()) {
      std::string missing;
      for (std::size_t id = 0; id < count; ++id) {
        missing += heard[id] ? "" : " " + nodeName(id);
      }
      throw RuntimeError("simulator: not every node announced itself ready (missing:" + missing +
                         ")");
    }
    ready.waitForData(0.005);
  }
}

std::uint64_t recorderWindow(const Options& o) {
  const int depth = dds::summarizeProfileSet(o.profiles).history_depth;
  if (depth < 8) {
    throw RuntimeError(o.profiles.file + ": profile '" + o.profiles.name + "' keeps a history of " +
                       std::to_string(depth) +
                       " samples; lockstep needs at least 8 (historyQos depth)");
  }
  return static_cast<std::uint64_t>(depth / 2);
}

void checkMode(const Options& o, bool announce) {
  if (o.mode == Mode::kLockstep) {
    recorderWindow(o);
  }
  // A deadline override changes the deadlines a set declares; on a set with none it would
  // change nothing, silently.
  if (o.profiles.overrides.deadline_s > 0.0 &&
      dds::summarizeProfileSet(o.profiles).deadline_s == 0.0) {
    throw RuntimeError(o.profiles.file + ": profile set '" + o.profiles.name +
                       "' declares no deadline for --deadline-ms (deadline_ms) to change; "
                       "strict_deadline has one");
  }
  if (announce && !o.in_one_process && o.mode == Mode::kLockstep &&
      !dds::summarizeProfileSet(o.profiles).reliable) {
    // Every lockstep read checks the step number, so a loss cannot go unnoticed.
    static std::once_flag once;
    std::call_once(once, [&] {
      std::fprintf(stderr,
                   "coop: note: profile '%s' is best effort: a lost sample stops the lockstep run "
                   "with an error (use 'reliable' to have it resent)\n",
                   o.profiles.name.c_str());
    });
  }
}

}  // namespace coop::runtime

#pragma once
// How the nodes of a run find each other before step 0: each waits until every match it needs
// exists, then says ready on the ready topic until its first input arrives; the simulator
// starts when it has heard every node. A sample written before both sides of a match exist
// can be lost, so no step-0 sample is.

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

/// The profile selection of a node's participant: the run's, as `identity`, with the
/// scenario's liveliness lease on every writer in real time (lockstep's barrier and step timeout
/// need none). Where the lease finds a dead writer, the nodes judge each other by it
/// (docs/faults.md, Nodes lost).
dds::ProfileSelection nodeProfiles(const Scenario& s, const Options& o,
                                   const std::string& identity);

/// How long an agent may be silent before its peers count it lost: in real time
/// agent_lost_after_s, or the step timeout where the lease finds a dead agent (a live one
/// silent for a while is then not lost: its arm is on the safe torque from the stale limit
/// on); in lockstep the step timeout.
double agentSilenceS(const Scenario& s, const Options& o, const dds::Participant& participant);

/// What finds a lost peer, for the statistics: "liveliness lease" or "silence".
inline const char* lossRuleText(const dds::Participant& participant) noexcept {
  return participant.leaseFindsDeadWriters() ? "liveliness lease" : "silence";
}

/// A security handshake with a discovered participant that has not completed for
/// kHandshakeStallS. Fast DDS 2.9.1 resends a handshake message after 0.5 s, then doubles the
/// wait: a handshake that loses four messages in a row still completes within 8 s. Measured
/// between processes under load, one pair of the five participants in about one run of five
/// never completed its handshake within the 120 s discovery timeout (docs/security.md); a
/// participant made anew, with a new identity on the wire, goes through a fresh handshake.
class HandshakeStalled : public RuntimeError {
 public:
  using RuntimeError::RuntimeError;
};
inline constexpr double kHandshakeStallS = 15.0;

/// What discovery has not matched yet, for the error after the discovery timeout: each
/// endpoint short of the matches it needs, with the remote endpoints discovery announced on its
/// topic ("discovered" beside too few matched points at matching, QoS or security, not at
/// discovery), then the participants discovered.
class UnmatchedReport {
 public:
  explicit UnmatchedReport(const dds::Participant& participant) : participant_(participant) {}
  std::string text() const {
    return missing_.empty() ? "nothing (matched just now)"
                            : missing_ + "; " + participant_.discoveryText();
  }
  /// An endpoint with `matched` of the `needed` remote endpoints of the run's nodes,
  /// `discovered` announced, and `outsiders` matched endpoints of listeners outside the run.
  void add(const std::string& what, int matched, int needed, int discovered, int outsiders = 0) {
    if (matched < needed) {
      missing_ +=
          (missing_.empty() ? "" : ", ") + what + " (" + std::to_string(matched) + " of " +
          std::to_string(needed) + " matched, " + std::to_string(discovered) + " discovered" +
          (outsiders > 0 ? ", " + std::to_string(outsiders) + " outside the run" : "") + ")";
    }
  }

 private:
  const dds::Participant& participant_;
  std::string missing_;
};

/// Waits until `ready` holds, or throws RuntimeError naming what `missing` reports; throws
/// HandshakeStalled when a handshake of the participant stalls (kHandshakeStallS).
void waitForDiscovery(const std::string& node, const Options& o,
                      const dds::Participant& participant, const std::function<bool()>& ready,
                      const std::function<std::string()>& missing);

/// Runs `attempt` (which makes a node's participant and waits for its discovery) again while it
/// throws HandshakeStalled, three tries in all; the participant of a failed try is gone before
/// the next. Prints a note before each new try.
template <typename Attempt>
auto retryStalledHandshakes(const Attempt& attempt) {
  for (int tries = 1;; ++tries) {
    try {
      return attempt();
    } catch (const HandshakeStalled& e) {
      if (tries == 3) {
        throw;
      }
      std::fprintf(stderr, "coop: note: %s; starting over with a new participant (try %d of 3)\n",
                   e.what(), tries + 1);
    }
  }
}

/// Announces `node_id` ready, with the digest of the scenario it loaded (scenarioDigest), every
/// few milliseconds until `started()` says its first input has arrived; throws when the
/// simulator does not start within the discovery timeout.
void announceReady(dds::Writer<msg::RecorderProgressMsgPubSubType>& ready, std::size_t node_id,
                   std::uint64_t scenario_digest, const std::function<bool(double)>& started,
                   const std::string& who, const Options& o);

/// The simulator's side: waits until every id of 0 .. count - 1 has said ready. Throws, naming
/// the node and both digests, when one loaded another scenario than `scenario_digest` (another
/// file, or other --set values): nodes that disagree on a parameter must not run together.
void awaitReady(dds::Reader<msg::RecorderProgressMsgPubSubType>& ready, std::size_t count,
                std::uint64_t scenario_digest, const Options& o);

/// Steps the simulator may run ahead of the recorder in lockstep: half the profile's history
/// depth, so no sample of the window is pushed out of a KEEP_LAST history. Throws naming the
/// profile when it is shallower than 8.
std::uint64_t recorderWindow(const Options& o);

/// Checks a node's options before any participant exists (a history too shallow for lockstep
/// fails here); `announce`: notes once that a best-effort lockstep stops on a loss.
void checkMode(const Options& o, bool announce = false);

}  // namespace coop::runtime

#pragma once
// How the nodes of a run find each other before step 0: each waits until every match it needs
// exists, then says ready on the ready topic until its first input arrives; the simulator
// starts when it has heard every node. A sample written before both sides of a match exist
// can be lost, so no step-0 sample is.

#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

/// Waits until `ready` holds, or throws RuntimeError naming what `missing` reports.
void waitForDiscovery(const std::string& node, const Options& o, const std::function<bool()>& ready,
                      const std::function<std::string()>& missing);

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

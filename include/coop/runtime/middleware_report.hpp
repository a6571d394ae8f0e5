#pragma once
// What the middleware did in a run, per node and per topic kind: one-way latency (the samples'
// ages when taken), latency-budget violations, samples lost, missed deadlines, and each node's
// CPU share and peak memory. summary.json carries it under "middleware".

#include <cstdint>
#include <nlohmann/json.hpp>

#include "coop/middleware/participant.hpp"
#include "coop/middleware/threads.hpp"

namespace coop::runtime {

/// A node's part, from its participant at the end of its run: {"topics": [per reader],
/// "usage": {"cpu_percent", "cpu_us_per_period", "wakeups_per_period",
/// "preemptions_per_period", "peak_rss_kib", "shared_process"}}. Counted from `at_start` (taken
/// when the run began) over `wall_s` and `periods` control periods; a wake-up is a voluntary
/// context switch of any thread (it blocked and was woken), a preemption an involuntary one.
/// `shared_process`: every node is a thread of one process, whose usage this is.
nlohmann::json nodeMiddlewareReport(const dds::Participant& participant,
                                    const dds::ProcessUsage& at_start, double wall_s,
                                    std::uint64_t periods, bool shared_process);

/// The run's part from the nodes' parts, keyed "simulator", "agent_<i>", "recorder" (absent ones
/// are skipped): {"topics": {kind: {"one_way_us", "histogram", "latency_budget_us",
/// "budget_violations", "samples_lost", "samples_rejected" (refused by the codec or the range
/// checks), "liveliness_lost" (writer lapses), "deadline_missed", "readers"}}, "nodes": {node:
/// usage}}.
/// Topics fold the readers of the control path (simulator and agents); the recorder, which
/// runs below them and takes late by design, is listed apart under "recorder_topics".
nlohmann::json summarizeMiddleware(const nlohmann::json& nodes);

}  // namespace coop::runtime

#include "coop/runtime/recorder_step.hpp"

#include "coop/runtime/handshake.hpp"

namespace coop::runtime {

RecorderStep::RecorderStep(const Scenario& scenario, const Options& options)
    : s(scenario),
      o(options),
      n(scenario.agentCount()),
      total(totalSteps(scenario)),
      topology(scenario, options.mode, options.topic_prefix),
      scheduling(scenario, options, NodeRole::kRecorder, "coop_recorder"),
      participant(options.domain, nodeProfiles(scenario, options, "recorder")),
      endpoints(participant, topology, {Role::kRecorder}),
      status(endpoints.reader<TopicKind::kPlantStatus>(Party::kTheNode)),
      progress(endpoints.writer<TopicKind::kRecorderProgress>()),
      ready(endpoints.writer<TopicKind::kReady>()),
      grasps_(graspsOf(scenario)) {
  record_.agents.resize(n);
}

void RecorderStep::connect() {
  checkMode(o);
  waitForDiscovery(
      "recorder", o, participant, [this] { return endpoints.matchedEverything(); },
      [this] { return endpoints.unmatched(); });
  announceReady(
      ready, 0, scenarioDigest(s), [this](double wait_s) { return status.waitForData(wait_s); },
      "recorder", o);
}

void RecorderStep::open() {
  recorder = std::make_unique<RunRecorder>(s, o.out_dir);
}

void RecorderStep::record(const codec::PlantStatus& plant, std::size_t k) {
  record_ = plant.record;
  record_.step = k;
  record_.time_s = stepTime(s, k);
  for (std::size_t i = 0; i < n; ++i) {
    recordAgentPlant(record_.object_desired, grasps_[i], plant.record.agents[i].actual,
                     record_.agents[i]);
    record_.agents[i].simulator_safe_torque = plant.stale[i] != 0;
    stale_commands += plant.stale[i];
  }
  recorder->record(record_);
  ++written;
  if (o.on_recorded) {
    o.on_recorded(record_.time_s);
  }
}

void RecorderStep::sayProgress(std::size_t k) noexcept {
  codec::stamp(progress_msg_.header(), 0, k, stepTime(s, k), msg::FRAME_WORLD);
  progress.write(progress_msg_);
}

}  // namespace coop::runtime

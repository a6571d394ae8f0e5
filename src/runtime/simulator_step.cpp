#include "coop/runtime/simulator_step.hpp"

#include <chrono>
#include <thread>

#include "coop/core/run/finite_check.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

// A reliable writer deleted right after its last sample can take it along: the tail waits
// this long for acknowledgements before the participant goes.
constexpr double kFinalAckTimeoutS = 1.0;

}  // namespace

SimulatorStep::SimulatorStep(const Scenario& s_in, const Options& o_in)
    : s(s_in),
      o(o_in),
      n(s_in.agentCount()),
      total(totalSteps(s_in)),
      topology(s_in, o_in.mode, o_in.topic_prefix),
      scheduling(s_in, o_in, NodeRole::kSimulator, "coop_simulator"),
      participant(o_in.domain, nodeProfiles(s_in, o_in, "simulator")),
      endpoints(participant, topology, {Role::kSimulator}),
      command(endpoints.readers<TopicKind::kCommand>(Party::kTheNode)),
      desired(endpoints.writer<TopicKind::kObjectDesired>()),
      object(endpoints.writer<TopicKind::kObjectState>()),
      status(endpoints.writer<TopicKind::kPlantStatus>()),
      progress(endpoints.reader<TopicKind::kRecorderProgress>(Party::kTheNode)),
      ready(endpoints.reader<TopicKind::kReady>(Party::kTheNode)),
      plant(s_in),
      holds(n, CommandHold(static_cast<std::uint64_t>(s_in.realtime.stale_periods))),
      torques(n, JointValues::Zero(s_in.jointCount())),
      plant_status(n, s_in.jointCount()),
      held_commands_(n) {
  for (codec::Command& c : held_commands_) {
    c.torque.setZero(s_in.jointCount());  // what the status reports before a first command
  }
  for (std::size_t i = 0; i < n; ++i) {
    gives_desired_.push_back(topology.stateCarriesDesired(i) ? 1 : 0);
    state.push_back(endpoints.writer<TopicKind::kState>(i));
    wrench.push_back(endpoints.writer<TopicKind::kExternalWrench>(i));
    round_trip.emplace_back(total);
    command_latency.emplace_back(total);
  }
  team_loss.count = static_cast<std::uint32_t>(n);
}

void SimulatorStep::connect() {
  checkMode(o, true);
  waitForDiscovery(
      "simulator", o, participant, [this] { return endpoints.matchedEverything(); },
      [this] { return endpoints.unmatched(); });
  awaitReady(ready, n + 1, scenarioDigest(s), o);  // the recorder is 0, the agents 1 .. N
}

// Each state at t_k goes out with the tip's h_ei and, for an agent that hears the leader, the
// desired object; the wrench and desired-object topics only for a listener.
void SimulatorStep::beginStep(std::size_t k) noexcept {
  plant.beginStep(k);
  const double t = stepTime(s, k);
  const CartesianState& desired_object = plant.desiredObject();
  if (desired.matched() > 0) {
    codec::stamp(object_msg_.header(), 0, k, t, msg::FRAME_WORLD);
    codec::encodeObject(desired_object, msg::OBJECT_DESIRED, object_msg_);
    desired.write(object_msg_);
  }
  // The sensor topics at the scenario's sensor rate in real time; lockstep needs every step.
  const bool sense = o.mode == Mode::kLockstep ||
                     k % static_cast<std::size_t>(s.realtime.sensor_period_steps) == 0;
  for (std::size_t i = 0; i < n && sense; ++i) {
    if (wrench[i].matched() > 0) {  // the agents take it from their state: for a listener
      codec::stamp(wrench_msg_.header(), i, k, t, msg::FRAME_WORLD);
      codec::encodeWrench(plant.externalWrench(i), wrench_msg_);
      wrench[i].write(wrench_msg_);
    }
    codec::stamp(state_msg_.header(), i, k, t, msg::FRAME_WORLD);
    codec::encodeState(plant.measurement(i), plant.appliedTorque(i), plant.externalWrench(i),
                       gives_desired_[i] != 0 ? &desired_object : nullptr, team_loss, state_msg_);
    state[i].write(state_msg_);
  }
  // Round trips run from the state the command answers: the newest one published.
  published_s = sense ? dds::monotonicSeconds() : published_s;
}

void SimulatorStep::holdCommand(std::size_t i, const codec::Command& c) noexcept {
  holds[i].accept(c.for_step, c.torque);
  if (holds[i].newestStep() == c.for_step) {  // CommandHold took it: the newest
    held_commands_[i] = c;
    plant_status.command_given[i] = 1;
  }
}

bool SimulatorStep::endStep(std::size_t k) noexcept {
  plant.endStep(torques);
  if (const NonFinite bad = firstNonFinite(plant.record())) {
    fault = "simulator: the run stopped at " + describeNonFinite(bad, k, stepTime(s, k));
    return false;
  }
  publishStatus(k);
  return true;
}

// Step k's record for the recorder, once integrated.
void SimulatorStep::publishStatus(std::size_t k) noexcept {
  plant_status.record = plant.record();
  for (std::size_t i = 0; i < n; ++i) {
    const codec::Command& c = held_commands_[i];
    CartesianState reference;  // the recorder logs its position
    reference.position = c.reference_position;
    recordAgentCommand(reference, c.torque, c.status, plant_status.record.agents[i]);
  }
  const double t = stepTime(s, k);
  codec::stamp(status_msg_.header(), 0, k, t, msg::FRAME_WORLD);
  codec::encodePlantStatus(plant_status, status_msg_);
  status.write(status_msg_);
  if (object.matched() > 0) {  // a write costs tens of microseconds: only for a listener
    codec::stamp(object_msg_.header(), 0, k, t, msg::FRAME_WORLD);
    codec::encodeObject(plant.record().object_actual, msg::OBJECT_MEASURED, object_msg_);
    object.write(object_msg_);
  }
}

// A participant that leaves while another still takes its samples can crash the other inside
// Fast DDS 2.9 (data sharing maps the writer's memory): hence the order of leaving.
void SimulatorStep::finishWrites(bool recorder_lost) noexcept {
  status.waitForAcknowledgments(kFinalAckTimeoutS);
  for (auto& w : state) {
    w.waitForAcknowledgments(kFinalAckTimeoutS);
  }
  const double until = dds::monotonicSeconds() + o.step_timeout_s;
  // A lost recorder stays matched until discovery drops it: nothing to wait for.
  while (status.matched() > 0 && !recorder_lost && dds::monotonicSeconds() < until &&
         !o.stopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

nlohmann::json SimulatorStep::latencyStats() const {
  nlohmann::json trips = nlohmann::json::array();
  nlohmann::json latencies = nlohmann::json::array();
  for (std::size_t i = 0; i < n; ++i) {
    trips.push_back(round_trip[i].summary());
    latencies.push_back(command_latency[i].summary());
  }
  return {{"state_to_command_round_trip_us", trips}, {"command_one_way_us", latencies}};
}

}  // namespace coop::runtime

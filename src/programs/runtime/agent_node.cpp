// An agent node: one arm's controller (admittance, load distribution, NTSM) between its
// inputs and its command; event driven in lockstep, a periodic thread in real time.

#include "coop/core/control/communication_graph.hpp"
#include "coop/msg/objectPubSubTypes.h"
#include "node_support.hpp"

namespace coop::runtime {

using namespace detail;  // NOLINT: the shared node helpers

nlohmann::json runAgent(const Scenario& s, const Options& o, std::size_t i) {
  checkMode(o);
  const std::size_t n = s.agentCount();
  if (i >= n) {
    throw RuntimeError("agent " + std::to_string(i + 1) + " is not in the scenario (it has " +
                       std::to_string(n) + " agents)");
  }
  const Topics topics{o.topic_prefix};
  const CommunicationGraph graph(s.adjacency, s.leader);
  const PhantomOmni nominal(s.arm.parameters);
  AgentSide side(s, nominal, graph, i);
  std::size_t hearers = 0;  // agents that hear agent i
  for (std::size_t j = 0; j < n; ++j) {
    hearers += graph.adjacency(j, i) > 0.0 ? 1 : 0;
  }

  Participant participant(o.domain, o.profiles);
  auto state = participant.reader<msg::AgentStateMsgPubSubType>(topics.agentState(i));
  auto wrench = participant.reader<msg::ExternalWrenchMsgPubSubType>(topics.externalWrench(i));
  std::vector<Reader<msg::ObjectStateMsgPubSubType>> desired;  // only when hearing the leader
  if (side.hearsLeader()) {
    desired.push_back(participant.reader<msg::ObjectStateMsgPubSubType>(topics.objectDesired()));
  }
  std::vector<Reader<msg::ReferenceStateMsgPubSubType>> neighbours;
  for (std::size_t j : side.neighbours()) {
    neighbours.push_back(participant.reader<msg::ReferenceStateMsgPubSubType>(topics.reference(j)));
  }
  auto reference = participant.writer<msg::ReferenceStateMsgPubSubType>(topics.reference(i));
  auto command = participant.writer<msg::JointTorqueCommandMsgPubSubType>(topics.command(i));
  auto ready = participant.writer<msg::RecorderProgressMsgPubSubType>(topics.ready());
  const std::string me = "agent " + std::to_string(i + 1);

  waitForDiscovery(
      me.c_str(), o,
      [&] {
        for (auto& r : neighbours) {
          if (r.matched() < 1) {
            return false;
          }
        }
        return state.matched() >= 1 && wrench.matched() >= 1 &&
               (desired.empty() || desired[0].matched() >= 1) &&
               reference.matched() >= static_cast<int>(hearers) + 1 && command.matched() >= 2 &&
               ready.matched() >= 1;
      },
      [&] { return std::string("the simulator, the recorder or a neighbour"); });
  announceReady(ready, i + 1, state, me, o);

  msg::AgentStateMsg state_msg;
  msg::ExternalWrenchMsg wrench_msg;
  msg::ObjectStateMsg desired_msg;
  msg::ReferenceStateMsg neighbour_msg;
  msg::ReferenceStateMsg reference_msg;
  msg::JointTorqueCommandMsg command_msg;
  std::vector<std::int64_t> newest(neighbours.size(), -1);  // newest step heard per neighbour
  AgentRecord record;
  CartesianState desired_object;
  const std::size_t total = totalSteps(s);
  std::size_t safe_steps = 0;
  // Step k's outputs: the reference (with the measured state) for the neighbours and the
  // recorder, and the joint torques for the simulator.
  auto publish = [&](std::uint64_t k, const AgentMeasurement& m, const Vec3& torque,
                     std::uint32_t status) {
    const double t = stepTime(s, static_cast<std::size_t>(k));
    const NeighbourSample sent = side.outgoing(m);
    stamp(reference_msg.header(), i, k, t, msg::FRAME_WORLD);
    toMsg(sent.reference, reference_msg.reference());
    toMsg(sent.measured, reference_msg.measured());
    reference.write(reference_msg);
    stamp(command_msg.header(), i, k, t, msg::FRAME_AGENT_BASE);
    command_msg.header().frame_agent_id(static_cast<uint32_t>(i));
    command_msg.joint_count(3);
    for (std::size_t j = 0; j < 3; ++j) {
      command_msg.torque()[j] = torque(static_cast<int>(j));
    }
    command_msg.for_sequence(k);
    command_msg.status(status);
    command.write(command_msg);
  };
  nlohmann::json stats{{"agent", i + 1}};
  dds::SampleStats state_latency(total);  // state written by the simulator -> taken here [us]
  if (o.mode == Mode::kLockstep) {
    std::atomic<std::size_t> next{0};  // the step to compute
    // Error contexts, built once: a step allocates nothing for them.
    const std::string what_state = me + ": state";
    const std::string what_wrench = me + ": external wrench";
    const std::string what_desired = me + ": desired object";
    std::vector<std::string> what_neighbour;
    for (std::size_t j : side.neighbours()) {
      what_neighbour.push_back(me + ": reference of agent " + std::to_string(j + 1));
    }
    bool have_state = false, have_wrench = false, have_desired = desired.empty();
    // Computes step `next` if all its inputs are there; false when something is missing.
    auto advance = [&]() {
      const std::size_t k = next;
      if (k >= total) {
        return false;
      }
      have_state = have_state || tryTakeStep(state, state_msg, k, what_state);
      have_wrench = have_wrench || tryTakeStep(wrench, wrench_msg, k, what_wrench);
      if (!desired.empty() && !have_desired) {
        have_desired = tryTakeStep(desired[0], desired_msg, k, what_desired);
      }
      if (!have_state || !have_wrench || !have_desired) {
        return false;
      }
      // Everything the neighbours sent up to step k - 1, as the in-process loop delivers it.
      for (std::size_t c = 0; c < neighbours.size(); ++c) {
        const std::size_t j = side.neighbours()[c];
        while (k > 0 && newest[c] < static_cast<std::int64_t>(k) - 1) {
          const std::string& what = what_neighbour[c];
          if (!tryTakeStep(neighbours[c], neighbour_msg, static_cast<std::size_t>(newest[c] + 1),
                           what)) {
            return false;
          }
          const NeighbourSample sample{fromMsg(neighbour_msg.reference()),
                                       fromMsg(neighbour_msg.measured())};
          requireFinite(dds::isFinite(sample.reference) && dds::isFinite(sample.measured), what, k);
          newest[c] = static_cast<std::int64_t>(neighbour_msg.header().sequence());
          side.receive(j, stepTime(s, static_cast<std::size_t>(newest[c])), sample);
        }
      }
      state_latency.add(ageUs(state_msg.header()));
      if (!desired.empty()) {
        desired_object = fromMsg(desired_msg.object());
        requireFinite(dds::isFinite(desired_object), what_desired, k);
      }
      const AgentMeasurement m = measurementOf(state_msg);
      requireFinite(dds::isFinite(m.tip) && m.q_rad.allFinite() && m.qdot_rad_s.allFinite(),
                    what_state, k);
      const Wrench h = fromMsg(wrench_msg.wrench());
      requireFinite(h.allFinite(), what_wrench, k);
      const AgentStepOutput<3>& out = side.step(stepTime(s, k), m, desired_object, h, record);
      safe_steps += out.status == AgentStepStatus::kOk ? 0 : 1;
      have_state = have_wrench = false;
      have_desired = desired.empty();
      next = k + 1;
      publish(k, m, out.joint_torque, out.status == AgentStepStatus::kOk ? 0u : 1u);
      return true;
    };
    EventPump pump(advance, [&] { return next >= total; });
    pump.listenTo(state);
    pump.listenTo(wrench);
    if (!desired.empty()) {
      pump.listenTo(desired[0]);
    }
    for (auto& r : neighbours) {
      pump.listenTo(r);
    }
    pump.runUntil([&] { return static_cast<std::uint64_t>(next); },
                  [&] { return me + ": waiting for its inputs of step " + std::to_string(next); },
                  o);
    pump.close();
  } else {
    // Real time: a periodic thread, phase-locked a little after the simulator's publication.
    // Each period takes the newest samples; with no new state for stale_limit periods it holds
    // its reference and sends gravity compensation (the safe action), and counts it.
    const dds::RealTimeSetup rt = dds::enterRealTime(s.realtime.agent_priority);
    for (const std::string& w : rt.warnings) {
      std::fprintf(stderr, "coop_agent %zu: warning: %s\n", i + 1, w.c_str());
    }
    const auto stale_limit = static_cast<std::uint64_t>(s.realtime.stale_periods);
    const PhantomOmni& arm = nominal;
    dds::SampleStats jitter(total), compute(total);
    std::uint64_t overruns = 0;
    std::uint64_t safe_periods = 0;
    std::int64_t last_state = -1;
    std::int64_t handled = -1;
    std::uint64_t since_state = 0;
    AgentMeasurement m;
    // Wait for the first state, then run periods at the agents' phase after its arrival.
    while (!state.take(state_msg)) {
      if (!state.waitForData(o.discovery_timeout_s) || (o.stop != nullptr && o.stop->load())) {
        throw RuntimeError(me + ": no state from the simulator");
      }
    }
    last_state = static_cast<std::int64_t>(state_msg.header().sequence());
    dds::PeriodicTimer timer(s.controlPeriod(),
                             dds::monotonicIn(s.realtime.agent_phase * s.controlPeriod()));
    while (handled + 1 < static_cast<std::int64_t>(total)) {
      if (o.stop != nullptr && o.stop->load()) {
        throw RuntimeError(me + ": stopped");
      }
      jitter.add(1e6 * timer.waitNext());
      const double woke = dds::monotonicSeconds();
      bool fresh = false;
      while (state.take(state_msg)) {
        fresh = true;
        last_state = static_cast<std::int64_t>(state_msg.header().sequence());
        state_latency.add(ageUs(state_msg.header()));
      }
      if (last_state > handled) {
        fresh = true;
      }
      while (wrench.take(wrench_msg)) {
      }
      if (!desired.empty()) {
        while (desired[0].take(desired_msg)) {
        }
        desired_object = fromMsg(desired_msg.object());
      }
      for (std::size_t c = 0; c < neighbours.size(); ++c) {
        while (neighbours[c].take(neighbour_msg)) {
          const NeighbourSample sample{fromMsg(neighbour_msg.reference()),
                                       fromMsg(neighbour_msg.measured())};
          if (dds::isFinite(sample.reference) && dds::isFinite(sample.measured)) {
            side.receive(side.neighbours()[c], stepTime(s, neighbour_msg.header().sequence()),
                         sample);
          }
        }
      }
      if (fresh && last_state > handled) {
        since_state = 0;
        m = measurementOf(state_msg);
        const Wrench h = fromMsg(wrench_msg.wrench());
        if (dds::isFinite(m.tip) && h.allFinite() && dds::isFinite(desired_object)) {
          const std::uint64_t k = static_cast<std::uint64_t>(last_state);
          const AgentStepOutput<3>& out = side.step(stepTime(s, k), m, desired_object, h, record);
          publish(k, m, out.joint_torque, out.status == AgentStepStatus::kOk ? 0u : 1u);
        }
        handled = last_state;
      } else if (++since_state > stale_limit && handled >= 0) {
        ++safe_periods;
        publish(static_cast<std::uint64_t>(handled), m, arm.gravity(m.q_rad), 1u);
        if (since_state > static_cast<std::uint64_t>(o.step_timeout_s * s.control_rate_hz)) {
          throw RuntimeError(me + ": no state from the simulator for " +
                             std::to_string(o.step_timeout_s) + " s");
        }
      }
      const double busy = dds::monotonicSeconds() - woke;
      compute.add(1e6 * busy);
      overruns += busy > s.controlPeriod() ? 1 : 0;
    }
    stats["wake_up_jitter_us"] = jitter.summary();
    stats["compute_us"] = compute.summary();
    stats["overruns"] = overruns;
    stats["safe_action_periods"] = safe_periods;
    stats["state_deadline_missed"] = state.deadlineMissed();
    stats["sched_fifo"] = rt.fifo_scheduling;
    stats["mlockall"] = rt.memory_locked;
  }
  // Stay until the simulator and the recorder have taken the last samples.
  const auto linger = Clock::now() + std::chrono::duration<double>(o.step_timeout_s);
  while (command.matched() > 0 && Clock::now() < linger && !(o.stop != nullptr && o.stop->load())) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  stats["safe_action_steps"] = safe_steps;
  stats["state_one_way_us"] = state_latency.summary();
  return stats;
}

}  // namespace coop::runtime

#include "coop/runtime/agent_step.hpp"

#include <chrono>
#include <thread>

#include "coop/core/run/finite_check.hpp"
#include "coop/runtime/handshake.hpp"

namespace coop::runtime {
namespace {

// A restarted agent takes participant id 64 + its index rather than the lowest free one, which
// is its dead predecessor's: a restarted agent that took it sometimes heard no participant at
// all (docs/faults_model.md, Known problems of the rejoin test). Fast DDS gives each domain
// room for 120 ids; the nodes of a run take 0 .. N + 1.
dds::ProfileSelection participantOf(const Scenario& s, const Options& o, std::size_t agent) {
  dds::ProfileSelection p = nodeProfiles(s, o, "agent_" + std::to_string(agent + 1));
  p.participant_id = o.rejoin ? 64 + static_cast<int>(agent) : -1;
  return p;
}

std::size_t checkedAgent(const Scenario& s, std::size_t i) {
  if (i >= s.agentCount()) {
    throw RuntimeError("agent " + std::to_string(i + 1) + " is not in the scenario (it has " +
                       std::to_string(s.agentCount()) + " agents)");
  }
  return i;
}

}  // namespace

JointValues RejoinRamp::blend(std::uint64_t k, const JointValues& gravity,
                              const JointValues& torque) const noexcept {
  const auto since = static_cast<std::int64_t>(k) - first_step;
  if (first_step < 0 || since >= steps) {
    return torque;
  }
  const double r = static_cast<double>(since) / static_cast<double>(steps);
  return (1.0 - r) * gravity + r * torque;
}

AgentStep::AgentStep(const Scenario& s_in, const Options& o_in, std::size_t agent)
    : s(s_in),
      o(o_in),
      i(checkedAgent(s_in, agent)),
      n(s_in.agentCount()),
      me("agent " + std::to_string(agent + 1)),
      total(totalSteps(s_in)),
      topology(s_in, o_in.mode, o_in.topic_prefix),
      graph(s_in.adjacency, s_in.leader),
      side(s_in, graph, agent),
      scheduling(s_in, o_in, NodeRole::kAgent, "coop_agent " + std::to_string(agent + 1)),
      participant(o_in.domain, participantOf(s_in, o_in, agent)),
      endpoints(participant, topology, {Role::kAgent, agent}),
      state(endpoints.reader<TopicKind::kState>(Party::kTheAgent)),
      neighbours(endpoints.readers<TopicKind::kReference>(Party::kHearers)),
      reference(endpoints.writer<TopicKind::kReference>(agent)),
      command(endpoints.writer<TopicKind::kCommand>(agent)),
      ready(endpoints.writer<TopicKind::kReady>()),
      state_latency(total) {
  if (topology.readsAs({Role::kAgent, agent}, TopicKind::kReference, Party::kHearers) !=
      side.neighbours()) {
    throw std::logic_error(me + ": the topology's neighbours are not the controller's");
  }
}

void AgentStep::connect() {
  checkMode(o);
  waitForDiscovery(
      me, o, participant, [this] { return endpoints.matchedEverything(); },
      [this] { return endpoints.unmatched(); });
  announceReady(
      ready, i + 1, scenarioDigest(s), [this](double wait_s) { return state.waitForData(wait_s); },
      me, o);
}

void AgentStep::publish(std::uint64_t k, const AgentMeasurement& m, const JointValues& torque,
                        AgentStepStatus status) noexcept {
  const double t = stepTime(s, static_cast<std::size_t>(k));
  const NeighbourSample& outgoing = side.outgoing(m);
  if (reference.matched() > 0) {  // the neighbours' (the recorder has it from the simulator)
    codec::stamp(reference_msg_.header(), i, k, t, msg::FRAME_WORLD);
    codec::encodeReference(outgoing, reference_msg_);
    reference.write(reference_msg_);
  }
  codec::stamp(command_msg_.header(), i, k, t, msg::FRAME_AGENT_BASE);
  codec::encodeCommand({torque, k, status, outgoing.reference.position}, i, command_msg_);
  command.write(command_msg_);
}

void AgentStep::stepAndPublish(std::uint64_t k, const AgentMeasurement& m) noexcept {
  const double t = stepTime(s, static_cast<std::size_t>(k));
  const ArmCommand& out = side.step(t, m, desired_object, wrench, record);
  NonFinite bad = nonFiniteTorque(out.joint_torque, i);
  bad = bad ? bad : nonFiniteReference(side.outgoing(m).reference, i);
  if (bad) {
    fault = me + ": the run stopped at " + describeNonFinite(bad, k, t) + ", not sent";
    return;
  }
  publish(k, m, rejoin.blend(k, side.controller().nominalGravity(m.q_rad), out.joint_torque),
          out.status);
}

// A participant that leaves while another still takes its samples can crash the other inside
// Fast DDS 2.9 (data sharing maps the writer's memory); the run's nodes therefore leave in the
// order recorder, simulator, agents.
void AgentStep::lingerForReaders() {
  command.waitForAcknowledgments(1.0);
  reference.waitForAcknowledgments(1.0);
  const auto until = std::chrono::steady_clock::now() +
                     std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                         std::chrono::duration<double>(o.step_timeout_s));
  while (command.matched() > 0 && std::chrono::steady_clock::now() < until && !o.stopRequested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace coop::runtime

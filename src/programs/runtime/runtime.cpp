#include "runtime.hpp"

#include <chrono>
#include <ctime>
#include <exception>
#include <mutex>
#include <sstream>
#include <thread>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/core/run/run_recorder.hpp"
#include "coop/middleware/conversions.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;
using dds::fromMsg;
using dds::Participant;
using dds::Reader;
using dds::toMsg;
using dds::Writer;

constexpr std::uint64_t kRecorderWindow = 16;  // steps the simulator may run ahead of the recorder

double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

void stamp(msg::Header& h, std::size_t agent_id, std::uint64_t sequence, double sim_time_s,
           msg::FrameKind frame) {
  h.agent_id(static_cast<uint32_t>(agent_id));
  h.sequence(sequence);
  toMsg(sim_time_s, h.sim_stamp());
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  h.wall_stamp().sec(static_cast<int32_t>(now.tv_sec));
  h.wall_stamp().nanosec(static_cast<uint32_t>(now.tv_nsec));
  h.frame(frame);
  h.frame_agent_id(0);
}

/// Waits until `ready` holds, or fails naming what `missing` reports.
void waitForDiscovery(const char* node, const Options& o, const std::function<bool()>& ready,
                      const std::function<std::string()>& missing) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.discovery_timeout_s);
  while (!ready()) {
    if (o.stop != nullptr && o.stop->load()) {
      throw RuntimeError(std::string(node) + ": stopped while waiting for discovery");
    }
    if (Clock::now() > deadline) {
      std::ostringstream m;
      m << node << ": discovery incomplete after " << o.discovery_timeout_s << " s: " << missing();
      throw RuntimeError(m.str());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

/// Takes samples until the one with header.sequence == k (lockstep): older ones are skipped,
/// a newer one is a protocol error, and a silent writer is a timeout.
template <typename PubSub>
void takeStep(Reader<PubSub>& reader, typename PubSub::type& sample, std::uint64_t k,
              const std::string& what, const Options& o) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.step_timeout_s);
  for (;;) {
    while (reader.take(sample)) {
      const std::uint64_t seq = sample.header().sequence();
      if (seq == k) {
        return;
      }
      if (seq > k) {
        std::ostringstream m;
        m << what << ": received step " << seq << " while waiting for step " << k;
        throw RuntimeError(m.str());
      }
    }
    if (o.stop != nullptr && o.stop->load()) {
      throw RuntimeError(what + ": stopped");
    }
    if (Clock::now() > deadline) {
      std::ostringstream m;
      m << what << ": nothing for step " << k << " within " << o.step_timeout_s
        << " s (is its publisher still running?)";
      throw RuntimeError(m.str());
    }
    reader.waitForData(0.05);
  }
}

AgentMeasurement measurementOf(const msg::AgentStateMsg& m) {
  AgentMeasurement out;
  for (int j = 0; j < 3; ++j) {
    out.q_rad(j) = m.joints().position()[static_cast<std::size_t>(j)];
    out.qdot_rad_s(j) = m.joints().velocity()[static_cast<std::size_t>(j)];
  }
  out.tip = fromMsg(m.tip());
  return out;
}

void requireFinite(bool ok, const std::string& what, std::uint64_t k) {
  if (!ok) {
    std::ostringstream m;
    m << what << " at step " << k << ": a non-finite or malformed sample on the wire; refusing it";
    throw RuntimeError(m.str());
  }
}

std::size_t leaderCount(const Scenario& s) {
  std::size_t count = 0;
  for (double b : s.leader) {
    count += b > 0.0 ? 1 : 0;
  }
  return count;
}

void requireLockstep(const Options& o) {
  if (o.mode != Mode::kLockstep) {
    throw RuntimeError("real-time mode is not implemented yet: use lockstep");
  }
  if (!dds::summarizeProfileSet(o.profiles).reliable) {
    throw RuntimeError(o.profiles.file + ": profile '" + o.profiles.name +
                       "' is best effort; lockstep must see every sample: use a reliable profile "
                       "(e.g. reliable)");
  }
}

}  // namespace

nlohmann::json runSimulator(const Scenario& s, const Options& o) {
  requireLockstep(o);
  const std::size_t n = s.agentCount();
  const Topics topics{o.topic_prefix};
  Participant participant(o.domain, o.profiles);
  std::vector<Writer<msg::AgentStateMsgPubSubType>> state;
  std::vector<Writer<msg::ExternalWrenchMsgPubSubType>> wrench;
  std::vector<Reader<msg::JointTorqueCommandMsgPubSubType>> command;
  for (std::size_t i = 0; i < n; ++i) {
    state.push_back(participant.writer<msg::AgentStateMsgPubSubType>(topics.agentState(i)));
    wrench.push_back(
        participant.writer<msg::ExternalWrenchMsgPubSubType>(topics.externalWrench(i)));
    command.push_back(participant.reader<msg::JointTorqueCommandMsgPubSubType>(topics.command(i)));
  }
  auto desired = participant.writer<msg::ObjectStateMsgPubSubType>(topics.objectDesired());
  auto object = participant.writer<msg::ObjectStateMsgPubSubType>(topics.objectState());
  auto status = participant.writer<msg::PlantStatusMsgPubSubType>(topics.plantStatus());
  auto progress = participant.reader<msg::RecorderProgressMsgPubSubType>(topics.recorderProgress());
  const int leaders = static_cast<int>(leaderCount(s));

  waitForDiscovery(
      "simulator", o,
      [&] {
        for (std::size_t i = 0; i < n; ++i) {
          // Each state goes to its agent and the recorder; each command comes from its agent.
          if (state[i].matched() < 2 || wrench[i].matched() < 1 || command[i].matched() < 1) {
            return false;
          }
        }
        return desired.matched() >= leaders && status.matched() >= 1 && progress.matched() >= 1;
      },
      [&] {
        std::string m;
        for (std::size_t i = 0; i < n; ++i) {
          if (command[i].matched() < 1) {
            m += "agent " + std::to_string(i + 1) + " (no command writer); ";
          }
        }
        if (progress.matched() < 1) {
          m += "the recorder; ";
        }
        return m.empty() ? std::string("some readers of the simulator's topics") : m;
      });

  PlantSide plant(s);
  const std::size_t total = totalSteps(s);
  std::vector<Vec3> torques(n, Vec3::Zero());
  msg::AgentStateMsg state_msg;
  msg::ExternalWrenchMsg wrench_msg;
  msg::JointTorqueCommandMsg command_msg;
  msg::ObjectStateMsg object_msg;
  msg::PlantStatusMsg status_msg;
  msg::RecorderProgressMsg progress_msg;
  std::uint64_t recorded = 0;  // steps the recorder has written
  const auto start = Clock::now();
  auto awaitRecorder = [&](std::uint64_t upto) {
    while (recorded < upto) {
      takeStep(progress, progress_msg, recorded, "recorder progress", o);
      recorded = progress_msg.header().sequence() + 1;
    }
  };
  for (std::size_t k = 0; k < total; ++k) {
    if (o.stop != nullptr && o.stop->load()) {
      throw RuntimeError("simulator: stopped at step " + std::to_string(k));
    }
    const double t = stepTime(s, k);
    plant.beginStep(k);
    if (leaders > 0) {
      stamp(object_msg.header(), 0, k, t, msg::FRAME_WORLD);
      object_msg.kind(msg::OBJECT_DESIRED);
      toMsg(plant.desiredObject(), object_msg.object());
      desired.write(object_msg);
    }
    for (std::size_t i = 0; i < n; ++i) {
      stamp(wrench_msg.header(), i, k, t, msg::FRAME_WORLD);
      toMsg(plant.externalWrench(i), wrench_msg.wrench());
      wrench[i].write(wrench_msg);
      const AgentMeasurement& m = plant.measurement(i);
      stamp(state_msg.header(), i, k, t, msg::FRAME_WORLD);
      toMsg(m.tip, state_msg.tip());
      state_msg.joints().joint_count(3);
      for (std::size_t j = 0; j < 3; ++j) {
        state_msg.joints().position()[j] = m.q_rad(static_cast<int>(j));
        state_msg.joints().velocity()[j] = m.qdot_rad_s(static_cast<int>(j));
        state_msg.joints().effort()[j] = plant.appliedTorque(i)(static_cast<int>(j));
      }
      state[i].write(state_msg);
    }
    for (std::size_t i = 0; i < n; ++i) {
      const std::string what = "simulator: command of agent " + std::to_string(i + 1);
      takeStep(command[i], command_msg, k, what, o);
      requireFinite(
          command_msg.joint_count() == 3,
          what + " (joint_count " + std::to_string(command_msg.joint_count()) + ", expected 3)", k);
      for (int j = 0; j < 3; ++j) {
        torques[i](j) = command_msg.torque()[static_cast<std::size_t>(j)];
      }
      requireFinite(torques[i].allFinite(), what, k);
    }
    plant.endStep(torques);

    const StepRecord& r = plant.record();
    stamp(status_msg.header(), 0, k, t, msg::FRAME_WORLD);
    toMsg(r.object_desired, status_msg.object_desired());
    toMsg(r.object_actual, status_msg.object_actual());
    toMsg(r.external_force, status_msg.external_force());
    status_msg.force_active(r.force_active ? 1 : 0);
    status_msg.constraint_violation_m(r.constraint_violation_m);
    status_msg.agent_count(static_cast<uint32_t>(n));
    for (std::size_t i = 0; i < n; ++i) {
      msg::AgentPlantStatus& a = status_msg.agents()[i];
      for (std::size_t j = 0; j < 3; ++j) {
        a.applied_torque()[j] = r.agents[i].torque_applied(static_cast<int>(j));
      }
      a.saturated_joints(static_cast<uint32_t>(r.agents[i].saturated_joints));
      a.command_stale(0);
      toMsg(r.agents[i].grasp_force, a.grasp_force());
      toMsg(r.agents[i].internal_force, a.internal_force());
    }
    status.write(status_msg);
    stamp(object_msg.header(), 0, k, t, msg::FRAME_WORLD);
    object_msg.kind(msg::OBJECT_MEASURED);
    toMsg(r.object_actual, object_msg.object());
    object.write(object_msg);
    if (k + 1 >= kRecorderWindow) {
      awaitRecorder(k + 1 - kRecorderWindow);
    }
  }
  awaitRecorder(total);
  const double wall = seconds(Clock::now() - start);
  return {{"steps", total}, {"wall_time_s", wall}};
}

nlohmann::json runAgent(const Scenario& s, const Options& o, std::size_t i) {
  requireLockstep(o);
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
               reference.matched() >= static_cast<int>(hearers) + 1 && command.matched() >= 2;
      },
      [&] { return std::string("the simulator, the recorder or a neighbour"); });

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
  for (std::size_t k = 0; k < total; ++k) {
    const double t = stepTime(s, k);
    takeStep(state, state_msg, k, me + ": state", o);
    takeStep(wrench, wrench_msg, k, me + ": external wrench", o);
    if (!desired.empty()) {
      takeStep(desired[0], desired_msg, k, me + ": desired object", o);
      desired_object = fromMsg(desired_msg.object());
      requireFinite(dds::isFinite(desired_object), me + ": desired object", k);
    }
    // Everything the neighbours sent up to step k - 1, as the in-process loop delivers it.
    for (std::size_t c = 0; c < neighbours.size(); ++c) {
      const std::size_t j = side.neighbours()[c];
      while (k > 0 && newest[c] < static_cast<std::int64_t>(k) - 1) {
        takeStep(neighbours[c], neighbour_msg, static_cast<std::uint64_t>(newest[c] + 1),
                 me + ": reference of agent " + std::to_string(j + 1), o);
        const NeighbourSample sample{fromMsg(neighbour_msg.reference()),
                                     fromMsg(neighbour_msg.measured())};
        requireFinite(dds::isFinite(sample.reference) && dds::isFinite(sample.measured),
                      me + ": reference of agent " + std::to_string(j + 1), k);
        newest[c] = static_cast<std::int64_t>(neighbour_msg.header().sequence());
        side.receive(j, stepTime(s, static_cast<std::size_t>(newest[c])), sample);
      }
    }
    const AgentMeasurement m = measurementOf(state_msg);
    requireFinite(dds::isFinite(m.tip) && m.q_rad.allFinite() && m.qdot_rad_s.allFinite(),
                  me + ": state", k);
    const Wrench h = fromMsg(wrench_msg.wrench());
    requireFinite(h.allFinite(), me + ": external wrench", k);

    const AgentStepOutput<3>& out = side.step(t, m, desired_object, h, record);
    safe_steps += out.status == AgentStepStatus::kOk ? 0 : 1;
    const NeighbourSample sent = side.outgoing(m);
    stamp(reference_msg.header(), i, k, t, msg::FRAME_WORLD);
    toMsg(sent.reference, reference_msg.reference());
    toMsg(sent.measured, reference_msg.measured());
    reference.write(reference_msg);
    stamp(command_msg.header(), i, k, t, msg::FRAME_AGENT_BASE);
    command_msg.header().frame_agent_id(static_cast<uint32_t>(i));
    command_msg.joint_count(3);
    for (std::size_t j = 0; j < 3; ++j) {
      command_msg.torque()[j] = out.joint_torque(static_cast<int>(j));
    }
    command_msg.for_sequence(k);
    command_msg.status(out.status == AgentStepStatus::kOk ? 0 : 1);
    command.write(command_msg);
  }
  // Stay until the simulator and the recorder have taken the last samples.
  const auto linger = Clock::now() + std::chrono::duration<double>(o.step_timeout_s);
  while (command.matched() > 0 && Clock::now() < linger && !(o.stop != nullptr && o.stop->load())) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return {{"agent", i + 1}, {"safe_action_steps", safe_steps}};
}

nlohmann::json runRecorder(const Scenario& s, const Options& o) {
  requireLockstep(o);
  const std::size_t n = s.agentCount();
  const Topics topics{o.topic_prefix};
  Participant participant(o.domain, o.profiles);
  auto status = participant.reader<msg::PlantStatusMsgPubSubType>(topics.plantStatus());
  std::vector<Reader<msg::AgentStateMsgPubSubType>> state;
  std::vector<Reader<msg::ReferenceStateMsgPubSubType>> reference;
  std::vector<Reader<msg::JointTorqueCommandMsgPubSubType>> command;
  for (std::size_t i = 0; i < n; ++i) {
    state.push_back(participant.reader<msg::AgentStateMsgPubSubType>(topics.agentState(i)));
    reference.push_back(participant.reader<msg::ReferenceStateMsgPubSubType>(topics.reference(i)));
    command.push_back(participant.reader<msg::JointTorqueCommandMsgPubSubType>(topics.command(i)));
  }
  auto progress = participant.writer<msg::RecorderProgressMsgPubSubType>(topics.recorderProgress());
  waitForDiscovery(
      "recorder", o,
      [&] {
        for (std::size_t i = 0; i < n; ++i) {
          if (state[i].matched() < 1 || reference[i].matched() < 1 || command[i].matched() < 1) {
            return false;
          }
        }
        return status.matched() >= 1 && progress.matched() >= 1;
      },
      [&] { return std::string("the simulator or an agent"); });

  std::vector<GraspGeometry> grasps;
  for (const ScenarioAgent& a : s.agents) {
    grasps.push_back(a.grasp);
  }
  RunRecorder recorder(s, o.out_dir);
  StepRecord record;
  record.agents.resize(n);
  msg::PlantStatusMsg status_msg;
  msg::AgentStateMsg state_msg;
  msg::ReferenceStateMsg reference_msg;
  msg::JointTorqueCommandMsg command_msg;
  msg::RecorderProgressMsg progress_msg;
  const std::size_t total = totalSteps(s);
  const auto start = Clock::now();
  for (std::size_t k = 0; k < total; ++k) {
    takeStep(status, status_msg, k, "recorder: plant status", o);
    record.step = k;
    record.time_s = stepTime(s, k);
    record.object_desired = fromMsg(status_msg.object_desired());
    record.object_actual = fromMsg(status_msg.object_actual());
    record.external_force = fromMsg(status_msg.external_force());
    record.force_active = status_msg.force_active() != 0;
    record.constraint_violation_m = status_msg.constraint_violation_m();
    for (std::size_t i = 0; i < n; ++i) {
      const std::string who = "recorder: agent " + std::to_string(i + 1);
      takeStep(state[i], state_msg, k, who + " state", o);
      takeStep(reference[i], reference_msg, k, who + " reference", o);
      takeStep(command[i], command_msg, k, who + " command", o);
      AgentRecord& a = record.agents[i];
      const msg::AgentPlantStatus& p = status_msg.agents()[i];
      a.desired = graspPointState(record.object_desired, grasps[i]);
      a.reference = fromMsg(reference_msg.reference());
      a.actual = fromMsg(state_msg.tip()).position;
      for (std::size_t j = 0; j < 3; ++j) {
        a.torque_commanded(static_cast<int>(j)) = command_msg.torque()[j];
        a.torque_applied(static_cast<int>(j)) = p.applied_torque()[j];
      }
      a.status = command_msg.status() == 0 ? AgentStepStatus::kOk : AgentStepStatus::kSingular;
      a.saturated_joints = static_cast<int>(p.saturated_joints());
      a.grasp_force = fromMsg(p.grasp_force());
      a.internal_force = fromMsg(p.internal_force());
    }
    recorder.record(record);
    stamp(progress_msg.header(), 0, k, record.time_s, msg::FRAME_WORLD);
    progress.write(progress_msg);
  }
  const double wall = seconds(Clock::now() - start);
  return recorder.finish(wall, {{"mode", "lockstep_dds"}, {"profile", o.profiles.name}});
}

nlohmann::json runInOneProcess(const Scenario& s, const Options& o) {
  std::mutex failure_lock;
  std::string failure;
  nlohmann::json summary;
  auto guarded = [&](const std::function<void()>& body) {
    return [&failure_lock, &failure, body] {
      try {
        body();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(failure_lock);
        if (failure.empty()) {
          failure = e.what();
        }
      }
    };
  };
  std::vector<std::thread> threads;
  threads.emplace_back(guarded([&] { summary = runRecorder(s, o); }));
  for (std::size_t i = 0; i < s.agentCount(); ++i) {
    threads.emplace_back(guarded([&s, &o, i] { runAgent(s, o, i); }));
  }
  threads.emplace_back(guarded([&] { runSimulator(s, o); }));
  for (std::thread& t : threads) {
    t.join();
  }
  if (!failure.empty()) {
    throw RuntimeError(failure);
  }
  return summary;
}

}  // namespace coop::runtime

// The recorder node: every topic of a run into the run folder of the in-process run.

#include "coop/core/run/run_recorder.hpp"
#include "node_support.hpp"

namespace coop::runtime {

using namespace detail;  // NOLINT: the shared node helpers

nlohmann::json runRecorder(const Scenario& s, const Options& o) {
  checkMode(o);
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
  auto ready = participant.writer<msg::RecorderProgressMsgPubSubType>(topics.ready());
  waitForDiscovery(
      "recorder", o,
      [&] {
        for (std::size_t i = 0; i < n; ++i) {
          if (state[i].matched() < 1 || reference[i].matched() < 1 || command[i].matched() < 1) {
            return false;
          }
        }
        return status.matched() >= 1 && progress.matched() >= 1 && ready.matched() >= 1;
      },
      [&] { return std::string("the simulator or an agent"); });
  announceReady(ready, 0, status, "recorder", o);

  std::vector<GraspGeometry> grasps;
  for (const ScenarioAgent& a : s.agents) {
    grasps.push_back(a.grasp);
  }
  RunRecorder recorder(s, o.out_dir);
  StepRecord record;
  record.agents.resize(n);
  msg::PlantStatusMsg status_msg;
  msg::RecorderProgressMsg progress_msg;
  const std::size_t total = totalSteps(s);
  const auto start = Clock::now();
  std::vector<msg::AgentStateMsg> state_msgs(n);
  std::vector<msg::ReferenceStateMsg> reference_msgs(n);
  std::vector<msg::JointTorqueCommandMsg> command_msgs(n);
  // Step k's record from the plant status and the newest agent samples taken for it.
  auto assemble = [&](std::size_t i) {
    AgentRecord& a = record.agents[i];
    const msg::AgentPlantStatus& p = status_msg.agents()[i];
    a.desired = graspPointState(record.object_desired, grasps[i]);
    a.reference = fromMsg(reference_msgs[i].reference());
    a.actual = fromMsg(state_msgs[i].tip()).position;
    for (std::size_t j = 0; j < 3; ++j) {
      a.torque_commanded(static_cast<int>(j)) = command_msgs[i].torque()[j];
      a.torque_applied(static_cast<int>(j)) = p.applied_torque()[j];
    }
    a.status = command_msgs[i].status() == 0 ? AgentStepStatus::kOk : AgentStepStatus::kSingular;
    a.saturated_joints = static_cast<int>(p.saturated_joints());
    a.grasp_force = fromMsg(p.grasp_force());
    a.internal_force = fromMsg(p.internal_force());
  };
  auto assemblePlant = [&](std::size_t k) {
    record.step = k;
    record.time_s = stepTime(s, k);
    record.object_desired = fromMsg(status_msg.object_desired());
    record.object_actual = fromMsg(status_msg.object_actual());
    record.external_force = fromMsg(status_msg.external_force());
    record.force_active = status_msg.force_active() != 0;
    record.constraint_violation_m = status_msg.constraint_violation_m();
  };
  std::size_t written = 0;
  std::uint64_t stale_commands = 0;
  if (o.mode == Mode::kLockstep) {
    // Polled from this thread, never from a delivering one: with intraprocess delivery that
    // would be the simulator's, and writing rows there would put the CSV on its critical path.
    // The simulator runs up to a window ahead; progress goes back every quarter of it.
    const std::uint64_t progress_stride = std::max<std::uint64_t>(1, recorderWindow(o) / 4);
    std::atomic<std::size_t> next{0};
    bool have_status = false;
    std::vector<bool> have_state(n, false), have_reference(n, false), have_command(n, false);
    // Topic names for messages ("agent 2 state"), built once.
    std::vector<std::string> state_name, reference_name, command_name;
    std::vector<std::string> what_state, what_reference, what_command;  // "recorder: " + name
    for (std::size_t i = 0; i < n; ++i) {
      const std::string agent = "agent " + std::to_string(i + 1);
      state_name.push_back(agent + " state");
      reference_name.push_back(agent + " reference");
      command_name.push_back(agent + " command");
      what_state.push_back("recorder: " + state_name.back());
      what_reference.push_back("recorder: " + reference_name.back());
      what_command.push_back("recorder: " + command_name.back());
    }
    auto advance = [&]() {
      const std::size_t k = next;
      if (k >= total) {
        return false;
      }
      have_status = have_status || tryTakeStep(status, status_msg, k, "recorder: plant status");
      bool complete = have_status;
      for (std::size_t i = 0; i < n; ++i) {
        if (!have_state[i]) {
          have_state[i] = tryTakeStep(state[i], state_msgs[i], k, what_state[i]);
        }
        if (!have_reference[i]) {
          have_reference[i] = tryTakeStep(reference[i], reference_msgs[i], k, what_reference[i]);
        }
        if (!have_command[i]) {
          have_command[i] = tryTakeStep(command[i], command_msgs[i], k, what_command[i]);
        }
        complete = complete && have_state[i] && have_reference[i] && have_command[i];
      }
      if (!complete) {
        return false;
      }
      assemblePlant(k);
      for (std::size_t i = 0; i < n; ++i) {
        assemble(i);
        have_state[i] = have_reference[i] = have_command[i] = false;
      }
      have_status = false;
      recorder.record(record);
      ++written;
      if (o.on_recorded) {
        o.on_recorded(record.time_s);
      }
      next = k + 1;
      if ((k + 1) % progress_stride == 0 || k + 1 == total) {
        stamp(progress_msg.header(), 0, k, record.time_s, msg::FRAME_WORLD);
        progress.write(progress_msg);
      }
      return true;
    };
    EventPump pump(advance, [&] { return next >= total; });
    pump.runUntil([&] { return static_cast<std::uint64_t>(next); },
                  [&] {
                    std::string m = "recorder: step " + std::to_string(next) + " lacks";
                    m += have_status ? "" : " the plant status,";
                    for (std::size_t i = 0; i < n; ++i) {
                      m += have_state[i] ? "" : " " + state_name[i] + ",";
                      m += have_reference[i] ? "" : " " + reference_name[i] + ",";
                      m += have_command[i] ? "" : " " + command_name[i] + ",";
                    }
                    m.pop_back();
                    return m + " (a best-effort profile may have lost it)";
                  },
                  o, 0.001);
    pump.close();
  } else {
    // Real time: a row per plant status that arrives, with the newest agent samples; samples
    // a best-effort profile lost are simply absent.
    auto last_status = Clock::now();
    for (;;) {
      if (o.stop != nullptr && o.stop->load()) {
        throw RuntimeError("recorder: stopped");
      }
      if (!status.take(status_msg)) {
        if (seconds(Clock::now() - last_status) > o.step_timeout_s) {
          break;  // the simulator has finished (or died: the launcher reports that)
        }
        status.waitForData(0.01);
        continue;
      }
      last_status = Clock::now();
      const std::size_t k = static_cast<std::size_t>(status_msg.header().sequence());
      assemblePlant(k);
      bool complete = true;
      for (std::size_t i = 0; i < n; ++i) {
        msg::AgentStateMsg st;
        while (state[i].take(st)) {
          state_msgs[i] = st;
        }
        msg::ReferenceStateMsg rf;
        while (reference[i].take(rf)) {
          reference_msgs[i] = rf;
        }
        msg::JointTorqueCommandMsg cm;
        while (command[i].take(cm)) {
          command_msgs[i] = cm;
        }
        stale_commands += status_msg.agents()[i].command_stale();
        assemble(i);
        // Until an agent's first reference and command arrive there is nothing to record.
        complete = complete && reference_msgs[i].header().wall_stamp().sec() != 0 &&
                   command_msgs[i].header().wall_stamp().sec() != 0;
      }
      if (complete) {
        recorder.record(record);
        ++written;
        if (o.on_recorded) {
          o.on_recorded(record.time_s);
        }
      }
      if (k + 1 >= total) {
        break;
      }
    }
  }
  const double wall = seconds(Clock::now() - start);
  return recorder.finish(wall,
                         {{"mode", o.mode == Mode::kLockstep ? "lockstep_dds" : "realtime_dds"},
                          {"profile", o.profiles.name},
                          {"steps_recorded", written},
                          {"steps_expected", total},
                          {"stale_command_steps", stale_commands}});
}

}  // namespace coop::runtime

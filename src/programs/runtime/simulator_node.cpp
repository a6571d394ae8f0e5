// The simulator node: the plant, the leader's desired object and the external force; in
// lockstep it ends each step when the last command arrives, in real time it steps on the clock.

#include "coop/msg/objectPubSubTypes.h"
#include "node_support.hpp"

namespace coop::runtime {

using namespace detail;  // NOLINT: the shared node helpers

nlohmann::json runSimulator(const Scenario& s, const Options& o) {
  checkMode(o, true);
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
  auto ready = participant.reader<msg::RecorderProgressMsgPubSubType>(topics.ready());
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
        return desired.matched() >= leaders && status.matched() >= 1 && progress.matched() >= 1 &&
               ready.matched() >= static_cast<int>(n) + 1;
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

  {
    // Every agent (ids 1 .. N) and the recorder (id 0) must have said ready.
    std::vector<bool> heard(n + 1, false);
    std::size_t count = 0;
    msg::RecorderProgressMsg m;
    const auto deadline = Clock::now() + std::chrono::duration<double>(o.discovery_timeout_s);
    while (count < n + 1) {
      while (ready.take(m)) {
        const std::size_t id = m.header().agent_id();
        if (id <= n && !heard[id]) {
          heard[id] = true;
          ++count;
        }
      }
      if (Clock::now() > deadline || (o.stop != nullptr && o.stop->load())) {
        throw RuntimeError("simulator: not every node announced itself ready");
      }
      ready.waitForData(0.005);
    }
  }
  PlantSide plant(s);
  const std::size_t total = totalSteps(s);
  std::vector<Vec3> torques(n, Vec3::Zero());
  std::vector<std::uint32_t> stale(n, 0);
  msg::AgentStateMsg state_msg;
  msg::ExternalWrenchMsg wrench_msg;
  msg::JointTorqueCommandMsg command_msg;
  msg::ObjectStateMsg object_msg;
  msg::PlantStatusMsg status_msg;
  msg::RecorderProgressMsg progress_msg;

  // Step k's inputs for the agents: the desired object, each h_ei and each state at t_k.
  auto publishInputs = [&](std::size_t k) {
    const double t = stepTime(s, k);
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
  };
  std::vector<std::string> what_command;  // built once: a step allocates nothing for them
  for (std::size_t i = 0; i < n; ++i) {
    what_command.push_back("simulator: command of agent " + std::to_string(i + 1));
  }
  auto readTorque = [&](std::size_t i, const msg::JointTorqueCommandMsg& received,
                        std::uint64_t k) {
    const std::string& what = what_command[i];
    if (received.joint_count() != 3) {
      requireFinite(
          false, what + " (joint_count " + std::to_string(received.joint_count()) + ", expected 3)",
          k);
    }
    Vec3 tau;
    for (int j = 0; j < 3; ++j) {
      tau(j) = received.torque()[static_cast<std::size_t>(j)];
    }
    requireFinite(tau.allFinite(), what, k);
    return tau;
  };
  // Step k's record for the recorder, once integrated.
  auto publishStatus = [&](std::size_t k) {
    const StepRecord& r = plant.record();
    const double t = stepTime(s, k);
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
      a.command_stale(stale[i]);
      toMsg(r.agents[i].grasp_force, a.grasp_force());
      toMsg(r.agents[i].internal_force, a.internal_force());
    }
    status.write(status_msg);
    if (object.matched() > 0) {  // a write costs tens of microseconds here: only for a listener
      stamp(object_msg.header(), 0, k, t, msg::FRAME_WORLD);
      object_msg.kind(msg::OBJECT_MEASURED);
      toMsg(r.object_actual, object_msg.object());
      object.write(object_msg);
    }
  };

  nlohmann::json stats{{"steps", total}};
  const auto start = Clock::now();
  // State published -> that agent's command taken: the project's round trip through DDS, the
  // agent's compute included [us].
  std::vector<dds::SampleStats> round_trip;
  std::vector<dds::SampleStats> command_latency;  // command written -> taken here [us]
  for (std::size_t i = 0; i < n; ++i) {
    round_trip.emplace_back(total);
    command_latency.emplace_back(total);
  }
  if (o.mode == Mode::kLockstep) {
    // Event driven, as the agents: step k's end runs in the thread that delivers its last
    // command (the agent's own with intraprocess delivery), so no thread of the simulator
    // wakes per step. The simulator runs at most `window` steps ahead of the recorder.
    const std::uint64_t window = recorderWindow(o);
    std::atomic<std::uint64_t> next{0};      // the step whose commands are awaited
    std::atomic<std::uint64_t> recorded{0};  // steps the recorder has written
    bool started = false;
    std::vector<bool> have_command(n, false);
    std::vector<msg::JointTorqueCommandMsg> command_msgs(n);
    double published = 0.0;
    auto advance = [&]() {
      while (progress.take(progress_msg)) {
        recorded = std::max(recorded.load(), progress_msg.header().sequence() + 1);
      }
      if (!started) {
        started = true;
        plant.beginStep(0);
        publishInputs(0);
        published = dds::monotonicSeconds();
        return true;
      }
      const std::uint64_t k = next;
      if (k >= total) {
        return false;
      }
      bool all = true;
      for (std::size_t i = 0; i < n; ++i) {
        if (!have_command[i]) {
          have_command[i] = tryTakeStep(command[i], command_msgs[i], k, what_command[i]);
          if (have_command[i]) {
            round_trip[i].add(1e6 * (dds::monotonicSeconds() - published));
            command_latency[i].add(ageUs(command_msgs[i].header()));
          }
        }
        all = all && have_command[i];
      }
      if (!all || (k + 1 >= window && recorded < k + 1 - window)) {
        return false;
      }
      for (std::size_t i = 0; i < n; ++i) {
        torques[i] = readTorque(i, command_msgs[i], k);
        have_command[i] = false;
      }
      plant.endStep(torques);
      publishStatus(k);
      next = k + 1;
      if (k + 1 < total) {
        plant.beginStep(k + 1);
        publishInputs(k + 1);
        published = dds::monotonicSeconds();
      }
      return true;
    };
    EventPump pump(advance, [&] { return next >= total && recorded >= total; });
    for (auto& c : command) {
      pump.listenTo(c);
    }
    pump.listenTo(progress);
    pump.runUntil([&] { return next.load() + recorded; },
                  [&] {
                    const std::uint64_t k = next;
                    std::string m = "simulator: at step " + std::to_string(k) + ", waiting for ";
                    for (std::size_t i = 0; i < n; ++i) {
                      if (k < total && !have_command[i]) {
                        m += "the command of agent " + std::to_string(i + 1) + ", ";
                      }
                    }
                    return m + "the recorder (it has written " + std::to_string(recorded.load()) +
                           " steps)";
                  },
                  o);
    pump.close();
  } else {
    // Real time: step k starts at t0 + k dt on the wall clock. The torques held over step k
    // are the newest commands at its end; a command older than the stale limit is replaced by
    // the safe torque (gravity compensation), and counted.
    const dds::RealTimeSetup rt = dds::enterRealTime(s.realtime.simulator_priority);
    for (const std::string& w : rt.warnings) {
      std::fprintf(stderr, "coop_simulator: warning: %s\n", w.c_str());
    }
    const auto stale_limit = static_cast<std::uint64_t>(s.realtime.stale_periods);
    dds::SampleStats jitter(total), compute(total);
    std::vector<std::uint64_t> safe_steps(n, 0);
    std::vector<std::int64_t> newest(n, -1);
    std::uint64_t overruns = 0;
    dds::PeriodicTimer timer(s.controlPeriod(), dds::monotonicIn(0.1));
    for (std::size_t k = 0; k < total; ++k) {
      if (o.stop != nullptr && o.stop->load()) {
        throw RuntimeError("simulator: stopped at step " + std::to_string(k));
      }
      jitter.add(1e6 * timer.waitNext());
      const double woke = dds::monotonicSeconds();
      plant.beginStep(k);
      publishInputs(k);
      // The period is the agents' time to answer; take what has arrived by its end.
      const double answer_by =
          timer.currentDeadline() + s.realtime.answer_window * s.controlPeriod();
      const double wait_from = dds::monotonicSeconds();
      // Blocking on each reader in turn (not polling): this thread, the highest priority of
      // the run, wakes only when a command arrives, and leaves the cores to the agents.
      for (std::size_t i = 0; i < n; ++i) {
        for (;;) {
          while (command[i].take(command_msg)) {
            torques[i] = readTorque(i, command_msg, k);
            newest[i] = static_cast<std::int64_t>(command_msg.for_sequence());
            if (newest[i] == static_cast<std::int64_t>(k)) {
              round_trip[i].add(1e6 * (dds::monotonicSeconds() - wait_from));
              command_latency[i].add(ageUs(command_msg.header()));
            }
          }
          const double left = answer_by - dds::monotonicSeconds();
          if (newest[i] == static_cast<std::int64_t>(k) || left <= 0.0 ||
              !command[i].waitForData(left)) {
            break;
          }
        }
      }
      const double waited = dds::monotonicSeconds() - wait_from;
      for (std::size_t i = 0; i < n; ++i) {
        stale[i] = newest[i] < 0 || static_cast<std::uint64_t>(newest[i]) + stale_limit < k ? 1 : 0;
        if (stale[i] != 0) {
          torques[i] = plant.safeTorque(i);
          ++safe_steps[i];
        }
      }
      plant.endStep(torques);
      publishStatus(k);
      // Compute time excludes the wait for the agents' answers, which is the agents' time.
      const double elapsed = dds::monotonicSeconds() - woke;
      compute.add(1e6 * (elapsed - waited));
      overruns += elapsed > s.controlPeriod() ? 1 : 0;
    }
    nlohmann::json deadline_missed = nlohmann::json::array();
    for (std::size_t i = 0; i < n; ++i) {
      deadline_missed.push_back(command[i].deadlineMissed());
    }
    stats["wake_up_jitter_us"] = jitter.summary();
    stats["compute_us"] = compute.summary();
    stats["overruns"] = overruns;
    stats["safe_torque_steps"] = safe_steps;
    stats["command_deadline_missed"] = deadline_missed;
    stats["sched_fifo"] = rt.fifo_scheduling;
    stats["mlockall"] = rt.memory_locked;
  }
  stats["wall_time_s"] = seconds(Clock::now() - start);
  stats["real_time_factor"] =
      static_cast<double>(total) * s.controlPeriod() / stats["wall_time_s"].get<double>();
  nlohmann::json trips = nlohmann::json::array();
  for (const dds::SampleStats& r : round_trip) {
    trips.push_back(r.summary());
  }
  stats["state_to_command_round_trip_us"] = trips;
  nlohmann::json latencies = nlohmann::json::array();
  for (const dds::SampleStats& c : command_latency) {
    latencies.push_back(c.summary());
  }
  stats["command_one_way_us"] = latencies;
  return stats;
}

}  // namespace coop::runtime

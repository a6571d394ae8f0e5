#include "runtime.hpp"

#include <chrono>
#include <condition_variable>
#include <ctime>
#include <exception>
#include <fstream>
#include <mutex>
#include <shared_mutex>
#include <sstream>
#include <thread>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/core/run/run_recorder.hpp"
#include "coop/middleware/conversions.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/timing.hpp"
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

/// Steps the simulator may run ahead of the recorder in lockstep: half the profile's history
/// depth, so no sample of the window is pushed out of a KEEP_LAST history. The recorder
/// reports its progress every quarter window.
std::uint64_t recorderWindow(const Options& o) {
  const int depth = dds::summarizeProfileSet(o.profiles).history_depth;
  if (depth < 8) {
    throw RuntimeError(o.profiles.file + ": profile '" + o.profiles.name + "' keeps a history of " +
                       std::to_string(depth) +
                       " samples; lockstep needs at least 8 (historyQos depth)");
  }
  return static_cast<std::uint64_t>(depth / 2);
}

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

/// Age of a sample [us]: now minus its wall stamp (CLOCK_REALTIME is one clock per host).
double ageUs(const msg::Header& h) {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return 1e6 * (static_cast<double>(now.tv_sec - h.wall_stamp().sec()) +
                1e-9 * (static_cast<double>(now.tv_nsec) -
                        static_cast<double>(h.wall_stamp().nanosec())));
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

/// Announces on the ready topic, every few milliseconds, that this node has completed its own
/// discovery, until `started()` (its first input has arrived). A sample written before both
/// sides of a match exist can be lost; the simulator starts only when every node has said
/// ready, so no step-0 sample is.
template <typename PubSub>
void announceReady(Writer<msg::RecorderProgressMsgPubSubType>& ready, std::size_t node_id,
                   Reader<PubSub>& first_input, const std::string& who, const Options& o) {
  msg::RecorderProgressMsg m;
  const auto deadline = Clock::now() + std::chrono::duration<double>(o.discovery_timeout_s);
  for (;;) {
    stamp(m.header(), node_id, 0, 0.0, msg::FRAME_WORLD);
    ready.write(m);
    if (first_input.waitForData(0.005)) {
      return;
    }
    if ((o.stop != nullptr && o.stop->load()) || Clock::now() > deadline) {
      throw RuntimeError(who + ": the simulator did not start within " +
                         std::to_string(o.discovery_timeout_s) + " s of discovery");
    }
  }
}

/// Takes samples until the one with header.sequence == k, if it has arrived (lockstep): older
/// ones are skipped, a newer one is a protocol error. False when step k is not there yet.
template <typename PubSub>
bool tryTakeStep(Reader<PubSub>& reader, typename PubSub::type& sample, std::uint64_t k,
                 const std::string& what) {
  while (reader.take(sample)) {
    const std::uint64_t seq = sample.header().sequence();
    if (seq == k) {
      return true;
    }
    if (seq > k) {
      throw RuntimeError(what + ": received step " + std::to_string(seq) +
                         " while waiting for step " + std::to_string(k));
    }
  }
  return false;
}

/// Runs a node's lockstep steps in whichever thread delivers their last input (with
/// intraprocess delivery, the writer's own, so a step passes without a context switch). One
/// pump at a time; a delivery that finds it busy leaves a note to look again, so no input is
/// missed and the pump never re-enters itself. The readers' callbacks outlive the pump: they
/// reach it through a gate that close() shuts, waiting for a running pump.
class EventPump {
 public:
  /// `advance` computes the next step if its inputs are there, returning false otherwise;
  /// `done` says the last step is computed, which wakes runUntil.
  EventPump(std::function<bool()> advance, std::function<bool()> done)
      : gate_(std::make_shared<Gate>()), done_(std::move(done)) {
    gate_->target = [this, advance = std::move(advance)] { pump(advance); };
  }
  ~EventPump() { close(); }
  EventPump(const EventPump&) = delete;
  EventPump& operator=(const EventPump&) = delete;

  template <typename PubSub>
  void listenTo(Reader<PubSub>& reader) {
    reader.onData([gate = gate_] {
      if (gate->lock.try_lock_shared()) {
        if (gate->target) {
          gate->target();
        }
        gate->lock.unlock_shared();
      }
    });
  }

  /// Waits, pumping from the calling thread as well every `poll_s`, until done, a
  /// failure, a stop or `step_timeout_s` without progress. Throws RuntimeError with the
  /// failure. Only the end and a failure wake this thread: a wake-up per step would cost a
  /// context switch per step.
  void runUntil(const std::function<std::uint64_t()>& progress,
                const std::function<std::string()>& waiting_for, const Options& o,
                double poll_s = 0.005) {
    std::uint64_t seen = progress();
    auto last = Clock::now();
    for (;;) {
      {
        std::shared_lock<std::shared_mutex> open(gate_->lock);
        if (gate_->target) {
          gate_->target();
        }
      }
      {
        std::unique_lock<std::mutex> lock(done_lock_);
        if (!failure_.empty()) {
          throw RuntimeError(failure_);
        }
        if (done_()) {
          return;
        }
        done_cv_.wait_for(lock, std::chrono::duration<double>(poll_s));
      }
      const std::uint64_t now = progress();
      if (now != seen) {
        seen = now;
        last = Clock::now();
      } else if (seconds(Clock::now() - last) > o.step_timeout_s) {
        throw RuntimeError(waiting_for() + ": nothing came within " +
                           std::to_string(o.step_timeout_s) + " s (is it still running?)");
      }
      if (o.stop != nullptr && o.stop->load()) {
        throw RuntimeError(waiting_for() + ": stopped");
      }
    }
  }

  void close() {
    std::unique_lock<std::shared_mutex> shut(gate_->lock);
    gate_->target = nullptr;
  }

 private:
  struct Gate {
    std::shared_mutex lock;
    std::function<void()> target;
  };

  void pump(const std::function<bool()>& advance) {
    again_.store(true);
    while (again_.exchange(false)) {
      std::unique_lock<std::mutex> lock(pump_lock_, std::try_to_lock);
      if (!lock.owns_lock()) {
        return;  // the holder will see again_
      }
      bool finished = false;
      try {
        while (advance()) {
        }
        finished = done_();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> done(done_lock_);
        if (failure_.empty()) {
          failure_ = e.what();
        }
        finished = true;
      }
      if (finished) {
        std::lock_guard<std::mutex> done(done_lock_);  // not lost between check and wait
        done_cv_.notify_all();
      }
    }
  }

  std::shared_ptr<Gate> gate_;
  std::function<bool()> done_;
  std::mutex pump_lock_;
  std::atomic<bool> again_{false};
  std::mutex done_lock_;
  std::condition_variable done_cv_;
  std::string failure_;
};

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

void checkMode(const Options& o, bool announce = false) {
  if (o.mode == Mode::kLockstep) {
    recorderWindow(o);  // a history too shallow for lockstep fails here, before discovery
  }
  if (announce && !o.in_one_process && o.mode == Mode::kLockstep &&
      !dds::summarizeProfileSet(o.profiles).reliable) {
    // Every lockstep read checks the step number, so a loss cannot go unnoticed.
    static std::once_flag once;
    std::call_once(once, [&] {
      std::fprintf(stderr,
                   "coop: note: profile '%s' is best effort: a lost sample stops the lockstep run "
                   "with an error (use 'reliable' to have it resent)\n",
                   o.profiles.name.c_str());
    });
  }
}

}  // namespace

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
    std::vector<std::string> what_state, what_reference, what_command;  // built once
    for (std::size_t i = 0; i < n; ++i) {
      const std::string who = "recorder: agent " + std::to_string(i + 1);
      what_state.push_back(who + " state");
      what_reference.push_back(who + " reference");
      what_command.push_back(who + " command");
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
                      m += have_state[i] ? "" : " " + what_state[i].substr(10) + ",";
                      m += have_reference[i] ? "" : " " + what_reference[i].substr(10) + ",";
                      m += have_command[i] ? "" : " " + what_command[i].substr(10) + ",";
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

nlohmann::json mergeRuntimeStats(const std::string& out_dir, const nlohmann::json& runtime_stats) {
  const std::string path = out_dir + "/summary.json";
  nlohmann::json summary;
  {
    std::ifstream in(path);
    if (!in) {
      throw RuntimeError(path + ": missing; the recorder did not finish");
    }
    summary = nlohmann::json::parse(in);
  }
  summary["runtime"] = runtime_stats;
  std::ofstream(path) << summary.dump(2) << "\n";
  return summary;
}

void writeStats(const Options& o, const nlohmann::json& stats) {
  if (!o.stats_file.empty()) {
    std::ofstream out(o.stats_file);
    out << stats.dump(2) << "\n";
    if (!out) {
      throw RuntimeError(o.stats_file + ": cannot be written");
    }
  }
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
  nlohmann::json simulator_stats;
  std::vector<nlohmann::json> agent_stats(s.agentCount());
  threads.emplace_back(guarded([&] { summary = runRecorder(s, o); }));
  for (std::size_t i = 0; i < s.agentCount(); ++i) {
    threads.emplace_back(
        guarded([&s, &o, &agent_stats, i] { agent_stats[i] = runAgent(s, o, i); }));
  }
  threads.emplace_back(guarded([&] { simulator_stats = runSimulator(s, o); }));
  for (std::thread& t : threads) {
    t.join();
  }
  if (!failure.empty()) {
    throw RuntimeError(failure);
  }
  return mergeRuntimeStats(
      o.out_dir,
      {{"processes", "one (threads)"}, {"simulator", simulator_stats}, {"agents", agent_stats}});
}

}  // namespace coop::runtime

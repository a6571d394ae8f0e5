#include "coop/runtime/recorder_node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "coop/runtime/handshake.hpp"
#include "coop/runtime/middleware_report.hpp"

namespace coop::runtime {
namespace {

using Clock = std::chrono::steady_clock;

std::vector<GraspGeometry> graspsOf(const Scenario& s) {
  std::vector<GraspGeometry> g;
  for (const ScenarioAgent& a : s.agents) {
    g.push_back(a.grasp);
  }
  return g;
}

}  // namespace

RecorderNode::RecorderNode(const Scenario& s, const Options& o)
    : s_(s),
      o_(o),
      n_(s.agentCount()),
      topology_(s, o.mode, o.topic_prefix),
      scheduling_(s, o, NodeRole::kRecorder, "coop_recorder"),
      participant_(o.domain, nodeProfiles(s, o, "recorder")),
      endpoints_(participant_, topology_, {Role::kRecorder}),
      status_(endpoints_.reader<TopicKind::kPlantStatus>(Party::kTheNode)),
      progress_(endpoints_.writer<TopicKind::kRecorderProgress>()),
      ready_(endpoints_.writer<TopicKind::kReady>()),
      grasps_(graspsOf(s)),
      total_(totalSteps(s)),
      status_inbox_(status_, codec::decodePlantStatus,
                    "recorder: " + topology_.topicText(TopicKind::kPlantStatus),
                    codec::PlantStatus(n_)),
      plant_status_(n_) {
  record_.agents.resize(n_);
  scheduling_.participantReady();
}

void RecorderNode::connect() {
  checkMode(o_);
  waitForDiscovery(
      "recorder", o_, participant_, [this] { return endpoints_.matchedEverything(); },
      [this] { return endpoints_.unmatched(); });
  announceReady(
      ready_, 0, scenarioDigest(s_), [this](double wait_s) { return status_.waitForData(wait_s); },
      "recorder", o_);
}

void RecorderNode::compose(const codec::PlantStatus& plant, std::size_t k) noexcept {
  record_ = plant.record;
  record_.step = k;
  record_.time_s = stepTime(s_, k);
  for (std::size_t i = 0; i < n_; ++i) {
    AgentRecord& a = record_.agents[i];
    recordAgentPlant(record_.object_desired, grasps_[i], plant.record.agents[i].actual, a);
    stale_commands_ += plant.stale[i];
  }
}

void RecorderNode::write() {
  recorder_->record(record_);
  ++written_;
  if (o_.on_recorded) {
    o_.on_recorded(record_.time_s);
  }
}

nlohmann::json RecorderNode::run() {
  recorder_ = std::make_unique<RunRecorder>(s_, o_.out_dir);
  const dds::ProcessUsage usage_at_start = dds::processUsage();
  const auto start = Clock::now();
  if (o_.mode == Mode::kLockstep) {
    runLockstep();
  } else {
    runRealTime();
  }
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  nlohmann::json extra{{"mode", o_.mode == Mode::kLockstep ? "lockstep_dds" : "realtime_dds"},
                       {"profile", o_.profiles.name},
                       {"steps_recorded", written_},
                       {"steps_expected", total_},
                       {"stale_command_steps", stale_commands_},
                       {"samples_rejected", rejected_}};
  if (o_.mode == Mode::kRealTime) {
    extra["recorder_scheduling"] = scheduling_.report();
  }
  extra["recorder_middleware"] =
      nodeMiddlewareReport(participant_, usage_at_start, wall, total_, o_.in_one_process);
  return recorder_->finish(wall, extra);
}

// ---- lockstep ------------------------------------------------------------------------------

Advance RecorderNode::lockstepAdvance() noexcept {
  const std::size_t k = next_;
  if (k >= total_) {
    return Advance::kWaiting;
  }
  const bool complete = pollStep(status_inbox_, k, fault_) == StepInput::kReady;
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  if (!complete) {
    return Advance::kWaiting;
  }
  compose(status_inbox_.value(), k);
  status_inbox_.consume();
  try {
    write();
  } catch (const std::exception& e) {  // the disk is full: the run cannot go on
    fault_ = e.what();
    return Advance::kFailed;
  }
  next_ = k + 1;
  if ((k + 1) % progress_stride_ == 0 || k + 1 == total_) {
    codec::stamp(progress_msg_.header(), 0, k, record_.time_s, msg::FRAME_WORLD);
    progress_.write(progress_msg_);
  }
  return Advance::kStepped;
}

std::string RecorderNode::lockstepMissing() const {
  return "recorder: step " + std::to_string(next_) + " lacks " +
         topology_.topicText(TopicKind::kPlantStatus) + " (a best-effort profile may have lost it)";
}

// Polled from this thread, never from a delivering one: with intraprocess delivery that would
// be the simulator's, and writing rows there would put the CSV on its critical path. The
// simulator runs up to a window ahead; progress goes back every quarter of it.
void RecorderNode::runLockstep() {
  progress_stride_ = std::max<std::uint64_t>(1, recorderWindow(o_) / 4);
  EventPump pump([this] { return lockstepAdvance(); }, [this] { return next_ >= total_; });
  pump.runUntil({[this] { return static_cast<std::uint64_t>(next_); }, [this] { return fault_; },
                 [this] { return lockstepMissing(); }},
                o_.step_timeout_s, o_.stop, 0.001);
  pump.close();
}

// ---- real time -----------------------------------------------------------------------------

// Before every agent's first command is in there is nothing to record.
bool RecorderNode::everyCommandGiven() const noexcept {
  return std::all_of(plant_status_.command_given.begin(), plant_status_.command_given.end(),
                     [](std::uint8_t given) { return given != 0; });
}

// A row per plant status that arrives; a status a best-effort profile lost is absent. The run ends
// with the simulator's last step, or when the simulator has gone (its status writer unmatched) or
// fell silent for the step timeout.
void RecorderNode::runRealTime() {
  auto last_status = Clock::now();
  for (;;) {
    if (o_.stopRequested()) {
      throw RuntimeError("recorder: stopped");
    }
    if (status_.take(status_msg_) != dds::TakeStatus::kTaken) {
      const double silent = std::chrono::duration<double>(Clock::now() - last_status).count();
      if (silent > o_.step_timeout_s || status_.matched() == 0) {
        break;
      }
      status_.waitForData(0.01);
      continue;
    }
    const auto k = static_cast<std::size_t>(status_msg_.header().sequence());
    if (!codec::keepTaken(status_, codec::decodePlantStatus(status_msg_, plant_status_),
                          status_msg_.header(), 0, total_, rejected_)) {
      continue;
    }
    last_status = Clock::now();
    if (everyCommandGiven()) {
      compose(plant_status_, k);
      write();
    }
    // A heartbeat on the progress topic, ten times a second: the simulator finds a lost
    // recorder by its silence (docs/faults.md, Recorder lost); nothing waits on it in real time.
    if (k >= next_heartbeat_) {
      codec::stamp(progress_msg_.header(), 0, k, record_.time_s, msg::FRAME_WORLD);
      progress_.write(progress_msg_);
      next_heartbeat_ = k + static_cast<std::size_t>(std::ceil(0.1 * s_.control_rate_hz));
    }
    if (k + 1 >= total_) {
      break;
    }
  }
}

}  // namespace coop::runtime

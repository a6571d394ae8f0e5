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
      reference_(endpoints_.readers<TopicKind::kReference>(Party::kTheNode)),
      command_(endpoints_.readers<TopicKind::kCommand>(Party::kTheNode)),
      progress_(endpoints_.writer<TopicKind::kRecorderProgress>()),
      ready_(endpoints_.writer<TopicKind::kReady>()),
      grasps_(graspsOf(s)),
      total_(totalSteps(s)),
      references_(n_),
      commands_(n_),
      status_inbox_(status_, codec::decodePlantStatus, "recorder: plant status",
                    codec::PlantStatus(n_)),
      plant_status_(n_),
      heard_(n_, 0) {
  record_.agents.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {  // the reader vectors are complete
    reference_inbox_.emplace_back(reference_[i], codec::decodeReference,
                                  "recorder: " + topology_.topicText(TopicKind::kReference, i));
    command_inbox_.emplace_back(command_[i], codec::decodeCommand,
                                "recorder: " + topology_.topicText(TopicKind::kCommand, i));
  }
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
    recordAgentCommand(references_[i].reference, commands_[i].torque, commands_[i].status, a);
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
  bool complete = pollStep(status_inbox_, k, fault_) == StepInput::kReady;
  for (std::size_t i = 0; i < n_; ++i) {
    complete = pollStep(reference_inbox_[i], k, fault_) == StepInput::kReady && complete;
    complete = pollStep(command_inbox_[i], k, fault_) == StepInput::kReady && complete;
  }
  if (!fault_.empty()) {
    return Advance::kFailed;
  }
  if (!complete) {
    return Advance::kWaiting;
  }
  for (std::size_t i = 0; i < n_; ++i) {
    references_[i] = reference_inbox_[i].value();
    commands_[i] = command_inbox_[i].value();
    reference_inbox_[i].consume();
    command_inbox_[i].consume();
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
  std::string m = "recorder: step " + std::to_string(next_) + " lacks";
  m += status_inbox_.ready() ? "" : " the plant status,";
  for (std::size_t i = 0; i < n_; ++i) {
    m += reference_inbox_[i].ready() ? ""
                                     : " " + topology_.topicText(TopicKind::kReference, i) + ",";
    m += command_inbox_[i].ready() ? "" : " " + topology_.topicText(TopicKind::kCommand, i) + ",";
  }
  m.pop_back();
  return m + " (a best-effort profile may have lost it)";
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

// A taken sample is kept or counted as refused (codec::keepTaken).
template <typename Reader>
bool RecorderNode::keep(Reader& reader, codec::Decoded decoded, const msg::Header& h,
                        std::size_t sender) noexcept {
  return codec::keepTaken(reader, decoded, h, sender, total_, rejected_);
}

// The newest reference and command of each agent; false until every agent's first reference
// and command are in (before that there is nothing to record).

bool RecorderNode::takeNewestAgentSamples() noexcept {
  bool complete = true;
  NeighbourSample reference;
  codec::Command command;
  for (std::size_t i = 0; i < n_; ++i) {
    while (reference_[i].take(reference_msg_) == dds::TakeStatus::kTaken) {
      if (keep(reference_[i], codec::decodeReference(reference_msg_, reference),
               reference_msg_.header(), i)) {
        references_[i] = reference;
        heard_[i] |= 1;
      }
    }
    while (command_[i].take(command_msg_) == dds::TakeStatus::kTaken) {
      if (keep(command_[i], codec::decodeCommand(command_msg_, command), command_msg_.header(),
               i)) {
        commands_[i] = command;
        heard_[i] |= 2;
      }
    }
    complete = complete && heard_[i] == 3;
  }
  return complete;
}

// A row per plant status that arrives, with the newest agent samples; samples a best-effort
// profile lost are absent. The run ends with the simulator's last step, or when the simulator
// has gone (its status writer unmatched) or fell silent for the step timeout.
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
    if (!keep(status_, codec::decodePlantStatus(status_msg_, plant_status_), status_msg_.header(),
              0)) {
      continue;
    }
    last_status = Clock::now();
    if (takeNewestAgentSamples()) {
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

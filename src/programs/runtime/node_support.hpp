#pragma once
// What the runtime's nodes share: header stamping, discovery and ready handshakes, lockstep
// step taking, the event pump that runs a node's steps in the delivering thread, and checks
// of samples and options. Internal to src/programs/runtime.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <ctime>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <sstream>
#include <string>
#include <thread>

#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/conversions.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "runtime.hpp"

namespace coop::runtime::detail {

using Clock = std::chrono::steady_clock;
using dds::fromMsg;
using dds::Participant;
using dds::Reader;
using dds::toMsg;
using dds::Writer;

/// Steps the simulator may run ahead of the recorder in lockstep: half the profile's history
/// depth, so no sample of the window is pushed out of a KEEP_LAST history. The recorder
/// reports its progress every quarter window.
inline std::uint64_t recorderWindow(const Options& o) {
  const int depth = dds::summarizeProfileSet(o.profiles).history_depth;
  if (depth < 8) {
    throw RuntimeError(o.profiles.file + ": profile '" + o.profiles.name + "' keeps a history of " +
                       std::to_string(depth) +
                       " samples; lockstep needs at least 8 (historyQos depth)");
  }
  return static_cast<std::uint64_t>(depth / 2);
}

inline double seconds(Clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

inline void stamp(msg::Header& h, std::size_t agent_id, std::uint64_t sequence, double sim_time_s,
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
inline double ageUs(const msg::Header& h) {
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  return 1e6 * (static_cast<double>(now.tv_sec - h.wall_stamp().sec()) +
                1e-9 * (static_cast<double>(now.tv_nsec) -
                        static_cast<double>(h.wall_stamp().nanosec())));
}

/// Waits until `ready` holds, or fails naming what `missing` reports.
inline void waitForDiscovery(const char* node, const Options& o, const std::function<bool()>& ready,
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

  // Whoever finds the pump busy leaves `again_` set; the holder looks at it after letting go
  // of the lock, so an arrival during the last look is never left unhandled.
  void pump(const std::function<bool()>& advance) {
    again_.store(true);
    do {
      std::unique_lock<std::mutex> lock(pump_lock_, std::try_to_lock);
      if (!lock.owns_lock()) {
        return;  // the holder will see again_
      }
      bool finished = false;
      try {
        while (again_.exchange(false)) {
          while (advance()) {
          }
        }
        finished = done_();
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> done(done_lock_);
        if (failure_.empty()) {
          failure_ = e.what();
        }
        finished = true;
      }
      lock.unlock();
      if (finished) {
        std::lock_guard<std::mutex> done(done_lock_);  // not lost between check and wait
        done_cv_.notify_all();
      }
    } while (again_.load());
  }

  std::shared_ptr<Gate> gate_;
  std::function<bool()> done_;
  std::mutex pump_lock_;
  std::atomic<bool> again_{false};
  std::mutex done_lock_;
  std::condition_variable done_cv_;
  std::string failure_;
};

inline AgentMeasurement measurementOf(const msg::AgentStateMsg& m) {
  AgentMeasurement out;
  for (int j = 0; j < 3; ++j) {
    out.q_rad(j) = m.joints().position()[static_cast<std::size_t>(j)];
    out.qdot_rad_s(j) = m.joints().velocity()[static_cast<std::size_t>(j)];
  }
  out.tip = fromMsg(m.tip());
  return out;
}

inline void requireFinite(bool ok, const std::string& what, std::uint64_t k) {
  if (!ok) {
    std::ostringstream m;
    m << what << " at step " << k << ": a non-finite or malformed sample on the wire; refusing it";
    throw RuntimeError(m.str());
  }
}

inline std::size_t leaderCount(const Scenario& s) {
  std::size_t count = 0;
  for (double b : s.leader) {
    count += b > 0.0 ? 1 : 0;
  }
  return count;
}

inline void checkMode(const Options& o, bool announce = false) {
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

}  // namespace coop::runtime::detail

#pragma once
// The loss of a remote node, judged from what one of this node's readers sees of that node's
// writer: valid samples that keep coming, the writer's liveliness (a lease Fast DDS checks, where
// a profile declares one; no shipped set does yet, docs/faults.md says why) and the match
// itself. Any node can watch any other through the reader of one of its topics: an agent the
// simulator (its state), the simulator the recorder (its progress topic) and each agent (its
// command), an agent a neighbour (its reference). Polled from the node's own loop; no allocation,
// no throw.
//
// The rule: a node is lost when no valid sample came from it for `silence_s` (for a node that
// answers this one, as an agent answers the simulator's states, counted from the first ask it
// left unanswered), or when its writer's lease lapsed (no matched writer of the topic is alive)
// or its match went, and no valid sample came for `grace_s`. The grace keeps a lease that lapses
// under load while samples still flow from counting as a loss; a rejected sample is not a sample
// from the node (it may come from another writer), and neither is another writer's lapsed lease
// while one lives.

#include <cstdint>
#include <limits>

#include "coop/middleware/participant.hpp"

namespace coop::runtime {

/// What one poll of a watch found.
enum class PeerChange {
  kNone,
  kLost,  // the node is lost from this poll on
  kBack,  // a valid sample came from a node counted lost
};

/// Why a node was counted lost.
enum class LossSign {
  kNone,
  kSilent,          // no valid sample for silence_s
  kLivelinessLost,  // the writer's lease lapsed, and nothing came for grace_s
  kUnmatched,       // the writer is gone (it left, or discovery dropped it), nothing for grace_s
};

inline const char* describe(LossSign s) noexcept {
  switch (s) {
    case LossSign::kSilent:
      return "silent";
    case LossSign::kLivelinessLost:
      return "liveliness lost";
    case LossSign::kUnmatched:
      return "unmatched";
    case LossSign::kNone:
      break;
  }
  return "present";
}

struct PeerLimits {
  /// Lost after this long without a valid sample [s]; infinity for a node that writes nothing
  /// in the phase watched (the recorder in real time), judged by liveliness and match only.
  double silence_s = std::numeric_limits<double>::infinity();
  /// A lapsed lease or a lost match counts once nothing came for this long [s].
  double grace_s = 0.0;
};

class PeerWatch {
 public:
  explicit PeerWatch(PeerLimits limits = {}) noexcept : limits_(limits) {}

  /// A valid sample from the node at now_s [s, any one clock]; the first one starts the watch
  /// (a node not yet heard is the handshake's to wait for, not a loss).
  void heard(double now_s) noexcept {
    started_ = true;
    last_heard_s_ = now_s;
    owes_ = false;
  }

  /// The node was asked at now_s for a sample it answers (an agent, for the state just
  /// published). Once a watch is told of asks, the node's silence counts from the first ask it
  /// has not answered, not from its last sample: while this node's own loop stood still it
  /// asked nothing, and the node's silence then is this node's doing, not a sign of its loss.
  void asked(double now_s) noexcept {
    answers_asks_ = true;
    if (!owes_) {
      owes_ = true;
      owed_since_s_ = now_s;
    }
  }

  /// Judges the node at now_s from what the reader reports of its writer.
  PeerChange update(double now_s, const dds::WriterLiveness& writer) noexcept {
    if (!started_) {
      return PeerChange::kNone;
    }
    if (lost_) {
      if (last_heard_s_ > lost_at_s_) {
        lost_ = false;
        sign_ = LossSign::kNone;
        return PeerChange::kBack;
      }
      return PeerChange::kNone;
    }
    const double quiet = !answers_asks_ ? now_s - last_heard_s_
                         : owes_        ? now_s - owed_since_s_
                                        : 0.0;
    const bool past_grace = quiet > limits_.grace_s;
    sign_ = quiet > limits_.silence_s                                 ? LossSign::kSilent
            : past_grace && writer.not_alive > 0 && writer.alive == 0 ? LossSign::kLivelinessLost
            : past_grace && writer.matched == 0                       ? LossSign::kUnmatched
                                                                      : LossSign::kNone;
    if (sign_ == LossSign::kNone) {
      return PeerChange::kNone;
    }
    lost_ = true;
    lost_at_s_ = now_s;
    ++losses_;
    return PeerChange::kLost;
  }

  bool lost() const noexcept { return lost_; }
  bool started() const noexcept { return started_; }
  /// Why the node is lost (kNone while present).
  LossSign sign() const noexcept { return sign_; }
  double lastHeardS() const noexcept { return last_heard_s_; }
  /// When the latest loss was found [s, the caller's clock].
  double lostAtS() const noexcept { return lost_at_s_; }
  std::uint64_t losses() const noexcept { return losses_; }
  const PeerLimits& limits() const noexcept { return limits_; }

 private:
  PeerLimits limits_;
  bool started_ = false;
  bool lost_ = false;
  LossSign sign_ = LossSign::kNone;
  double last_heard_s_ = 0.0;
  bool answers_asks_ = false;  // asked() was called: silence counts from the first open ask
  bool owes_ = false;          // an ask is not answered yet
  double owed_since_s_ = 0.0;  // the first unanswered ask [s]
  double lost_at_s_ = 0.0;
  std::uint64_t losses_ = 0;
};

/// A node's loss as another node reports it (an agent's peers, from the simulator's word in
/// each state sample): lost while the report says so, back when it no longer does.
class ReportedLoss {
 public:
  PeerChange update(LossSign reported) noexcept {
    if (!lost_ && reported != LossSign::kNone) {
      lost_ = true;
      sign_ = reported;
      ++losses_;
      return PeerChange::kLost;
    }
    if (lost_ && reported == LossSign::kNone) {
      lost_ = false;
      sign_ = LossSign::kNone;
      return PeerChange::kBack;
    }
    return PeerChange::kNone;
  }
  bool lost() const noexcept { return lost_; }
  LossSign sign() const noexcept { return sign_; }
  std::uint64_t losses() const noexcept { return losses_; }

 private:
  bool lost_ = false;
  LossSign sign_ = LossSign::kNone;
  std::uint64_t losses_ = 0;
};

/// When a watched node was lost and back, by step: the first loss (and why) and the first
/// return after it, and the latest of each (a loaded machine may count a node lost for a
/// moment before the loss that matters).
struct LossRecord {
  std::int64_t lost_step = -1;
  std::int64_t back_step = -1;
  std::int64_t last_lost_step = -1;
  std::int64_t last_back_step = -1;
  LossSign sign = LossSign::kNone;  // why it was counted lost the first time

  /// What one poll found at `step`; `why` is the watch's sign at that poll.
  void note(PeerChange change, std::int64_t step, LossSign why) noexcept {
    if (change == PeerChange::kLost) {
      sign = lost_step < 0 ? why : sign;
      lost_step = lost_step < 0 ? step : lost_step;
      last_lost_step = step;
    } else if (change == PeerChange::kBack) {
      back_step = back_step < 0 ? step : back_step;
      last_back_step = step;
    }
  }
};

/// A node's losses as the run's statistics give them; lost_at_t_s is the first loss's time.
/// `w`: a PeerWatch or a ReportedLoss.
template <typename Watch>
nlohmann::json lossReport(const LossRecord& r, const Watch& w, double lost_at_t_s) {
  return {{"lost_at_step", r.lost_step},
          {"lost_at_t_s", lost_at_t_s},
          {"back_at_step", r.back_step},
          {"last_lost_at_step", r.last_lost_step},
          {"last_back_at_step", r.last_back_step},
          {"losses", w.losses()},
          {"lost_at_end", w.lost()},
          {"sign", describe(r.sign)}};
}

}  // namespace coop::runtime

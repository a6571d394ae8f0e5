// The parts of the fault rules that need no DDS: when a watched node counts as lost and back
// (peer_watch.hpp), what the codec calls a sample of another run, and a lockstep inbox that
// refuses a bad sample whatever step it claims, and which states an agent takes as the
// simulator's (state_schedule.hpp).

#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <string>

#include "coop/runtime/codec.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/peer_watch.hpp"
#include "coop/runtime/state_schedule.hpp"

namespace coop::runtime {
namespace {

constexpr dds::WriterLiveness kAlive{1, 1, 0};
constexpr dds::WriterLiveness kLapsed{1, 0, 1};
constexpr dds::WriterLiveness kGone{0, 0, 0};

TEST(PeerWatch, ANodeNotYetHeardIsNeverLost) {
  PeerWatch w({1.0, 0.003});
  EXPECT_EQ(w.update(100.0, kGone), PeerChange::kNone);
  EXPECT_FALSE(w.lost());
}

TEST(PeerWatch, SilenceAloneLosesANodeAfterItsLimit) {
  PeerWatch w({1.0, 0.003});
  w.heard(10.0);
  EXPECT_EQ(w.update(10.999, kAlive), PeerChange::kNone) << "within the silence limit";
  EXPECT_EQ(w.update(11.001, kAlive), PeerChange::kLost);
  EXPECT_EQ(w.sign(), LossSign::kSilent);
  EXPECT_DOUBLE_EQ(w.lostAtS(), 11.001);
  EXPECT_EQ(w.update(11.5, kAlive), PeerChange::kNone) << "a loss is reported once";
  EXPECT_TRUE(w.lost());
}

// The simulator's loop stood still (stopped, or held by the kernel's real-time cap): it
// published no state, so its agents had nothing to answer. Their silence counts from the first
// state they left unanswered, after the stop, not from their last command before it.
TEST(PeerWatch, ANodeThatAnswersIsSilentOnlyFromTheFirstAskItLeftUnanswered) {
  PeerWatch w({0.05, 0.003});
  w.asked(10.0);
  w.heard(10.0005);
  // This node stops for 80 ms, then asks again.
  w.asked(10.0805);
  EXPECT_EQ(w.update(10.081, kAlive), PeerChange::kNone) << "its stop is not the node's silence";
  w.heard(10.0812);
  w.asked(10.0815);
  w.asked(10.0825);  // a second ask does not restart the count
  EXPECT_EQ(w.update(10.1310, kAlive), PeerChange::kNone) << "49.5 ms since the open ask";
  EXPECT_EQ(w.update(10.1320, kAlive), PeerChange::kLost) << "50.5 ms since the open ask";
  EXPECT_EQ(w.sign(), LossSign::kSilent);
}

TEST(PeerWatch, ALapsedLeaseCountsOnlyAfterTheGraceWithoutSamples) {
  PeerWatch w({1.0, 0.003});
  w.heard(10.0);
  EXPECT_EQ(w.update(10.002, kLapsed), PeerChange::kNone) << "samples came within the grace";
  w.heard(10.0025);
  EXPECT_EQ(w.update(10.004, kLapsed), PeerChange::kNone);
  EXPECT_EQ(w.update(10.006, kLapsed), PeerChange::kLost);
  EXPECT_EQ(w.sign(), LossSign::kLivelinessLost);
  EXPECT_DOUBLE_EQ(w.lastHeardS(), 10.0025);
}

// A second writer of the topic (a rogue that stopped, or a node's earlier incarnation) whose
// lease lapsed is not the node's loss while the node's own writer lives: only silence is.
TEST(PeerWatch, AnotherWritersLapsedLeaseIsNotALossWhileOneWriterLives) {
  PeerWatch w({1.0, 0.003});
  w.heard(10.0);
  constexpr dds::WriterLiveness kOneOfTwoLapsed{2, 1, 1};
  EXPECT_EQ(w.update(10.010, kOneOfTwoLapsed), PeerChange::kNone);
  EXPECT_EQ(w.update(11.5, kOneOfTwoLapsed), PeerChange::kLost);
  EXPECT_EQ(w.sign(), LossSign::kSilent);
}

TEST(PeerWatch, AnUnmatchedWriterCountsAfterTheGrace) {
  PeerWatch w({1.0, 0.003});
  w.heard(10.0);
  EXPECT_EQ(w.update(10.002, kGone), PeerChange::kNone);
  EXPECT_EQ(w.update(10.004, kGone), PeerChange::kLost);
  EXPECT_EQ(w.sign(), LossSign::kUnmatched);
}

TEST(PeerWatch, ASampleAfterTheLossBringsTheNodeBack) {
  PeerWatch w({1.0, 0.003});
  w.heard(10.0);
  ASSERT_EQ(w.update(10.01, kLapsed), PeerChange::kLost);
  EXPECT_EQ(w.update(10.02, kAlive), PeerChange::kNone) << "liveliness alone is no sample";
  w.heard(10.03);
  EXPECT_EQ(w.update(10.03, kAlive), PeerChange::kBack);
  EXPECT_FALSE(w.lost());
  EXPECT_EQ(w.sign(), LossSign::kNone);
  ASSERT_EQ(w.update(10.05, kGone), PeerChange::kLost);
  EXPECT_EQ(w.losses(), 2u);
}

TEST(PeerWatch, WithoutASilenceLimitOnlyLivelinessOrTheMatchLoseANode) {
  PeerWatch w({std::numeric_limits<double>::infinity(), 0.003});
  w.heard(0.0);
  EXPECT_EQ(w.update(1e6, kAlive), PeerChange::kNone);
  EXPECT_EQ(w.update(1e6, kLapsed), PeerChange::kLost);
}

// The first loss keeps its step and sign; the latest loss and return follow each episode, so a
// brief loss before the one that matters hides neither.
TEST(LossRecord, KeepsTheFirstLossAndFollowsTheLatest) {
  LossRecord r;
  r.note(PeerChange::kNone, 5, LossSign::kNone);
  EXPECT_EQ(r.lost_step, -1);
  r.note(PeerChange::kLost, 10, LossSign::kSilent);
  r.note(PeerChange::kBack, 12, LossSign::kNone);
  r.note(PeerChange::kLost, 50, LossSign::kUnmatched);
  r.note(PeerChange::kBack, 80, LossSign::kNone);
  EXPECT_EQ(r.lost_step, 10);
  EXPECT_EQ(r.sign, LossSign::kSilent);
  EXPECT_EQ(r.back_step, 12);
  EXPECT_EQ(r.last_lost_step, 50);
  EXPECT_EQ(r.last_back_step, 80);
  PeerWatch w({1.0, 0.003});
  w.heard(0.0);
  const nlohmann::json j = lossReport(r, w, 0.01);
  EXPECT_EQ(j["last_back_at_step"], 80);
  EXPECT_EQ(j["sign"], "silent");
  EXPECT_EQ(j["lost_at_end"], false);
}

TEST(Codec, ASampleOfAnotherAgentOrBeyondTheRunIsOutOfRange) {
  msg::Header h;
  codec::stamp(h, 1, 99, 0.099, msg::FRAME_WORLD);
  EXPECT_EQ(codec::checkOrigin(h, 1, 100), codec::Decoded::kOk);
  EXPECT_EQ(codec::checkOrigin(h, 2, 100), codec::Decoded::kOutOfRange) << "another agent's";
  EXPECT_EQ(codec::checkOrigin(h, 1, 99), codec::Decoded::kOutOfRange) << "beyond the run";
  EXPECT_NE(std::string(codec::describe(codec::Decoded::kOutOfRange)).find("not of this run"),
            std::string::npos);
}

struct QueueReader {
  using Message = msg::JointTorqueCommandMsg;
  std::deque<Message> queue;
  dds::TakeStatus take(Message& m) {
    if (queue.empty()) {
      return dds::TakeStatus::kNoSample;
    }
    m = queue.front();
    queue.pop_front();
    return dds::TakeStatus::kTaken;
  }
  void send(std::uint64_t step, double torque) {
    Message m;
    codec::encodeCommand({Vec3::Constant(torque), step, AgentStepStatus::kOk}, 0, m);
    m.header().sequence(step);
    queue.push_back(m);
  }
};

// A rogue sample with an old step number is not skipped unread: lockstep stops on it, naming
// the step awaited and the one the sample claims.
TEST(LockstepInbox, RefusesANonFiniteSampleThatClaimsAnOlderStep) {
  QueueReader r;
  LockstepInbox<QueueReader, codec::Command> inbox(r, codec::decodeCommand, "command of agent 1");
  r.send(0, 0.1);
  ASSERT_EQ(inbox.poll(0), StepInput::kReady);
  inbox.consume();
  r.send(0, std::nan(""));
  r.send(1, 0.2);
  std::string fault;
  EXPECT_EQ(pollStep(inbox, 1, fault), StepInput::kMalformed);
  EXPECT_NE(fault.find("command of agent 1 at step 1 (a sample stamped step 0)"), std::string::npos)
      << fault;
  EXPECT_NE(fault.find("non-finite"), std::string::npos) << fault;
}

// ---- the simulator's schedule (state_schedule.hpp) -----------------------------------------

// 1 kHz, step 0 published at t = 100 s, a stale limit of 3 steps.
const StateSchedule kSchedule{100.0, 1e-3, 3};

TEST(StateSchedule, AStateWithinTheStaleLimitAheadOfThePeriodIsInRange) {
  // Published early (a clock offset), still within period + stale + 1.
  EXPECT_TRUE(stateInRange(504, 0.0, 500, kSchedule, 0.0));
  EXPECT_TRUE(stateInRange(10, 0.0, 500, kSchedule, 0.0)) << "a late state is not ahead";
}

TEST(StateSchedule, AnAgentThatFellBehindTakesTheSimulatorsStatesAgain) {
  // The agent's thread stalled: it is in period 500 while the simulator published step 900 at
  // its time on the schedule (t = 100.9 s, 0.2 ms late).
  EXPECT_TRUE(stateInRange(900, 100.9002, 500, kSchedule, 0.0));
  // Up to the stale limit earlier than the schedule (clock offsets between hosts).
  EXPECT_TRUE(stateInRange(900, 100.897, 500, kSchedule, 0.0));
}

TEST(StateSchedule, AStateClaimingAStepTheScheduleHasNotReachedIsSetAside) {
  // At t = 100.5 s (step 500 on the schedule) a writer claims step 900.
  EXPECT_FALSE(stateInRange(900, 100.5, 500, kSchedule, 0.0));
  // Just beyond the stale limit before its step's time.
  EXPECT_FALSE(stateInRange(900, 100.8969, 500, kSchedule, 0.0));
}

// Every early state came 20 ms late (a stall of the simulator at the start), so the schedule
// taken from them is 20 ms behind the simulator's: each later state on time claims a step that
// schedule has not reached. Set aside while states come, taken after the stale limit without
// one, which moves the schedule to it.
TEST(StateSchedule, AnAgentWhoseScheduleCameFromLateStatesTakesTheNextAfterTheStaleLimit) {
  const StateSchedule late{100.020, 1e-3, 3};  // the simulator's step 0 was at t = 100 s
  EXPECT_FALSE(stateInRange(900, 100.900, 880, late, 0.002));
  EXPECT_TRUE(stateInRange(900, 100.900, 880, late, 0.0031));
}

}  // namespace
}  // namespace coop::runtime

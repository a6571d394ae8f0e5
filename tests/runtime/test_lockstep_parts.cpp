// The lockstep protocol's parts without DDS: the inbox tells every outcome of a take apart,
// and the event pump runs each step once, in order, whichever thread delivers.

#include <gtest/gtest.h>

#include <atomic>
#include <deque>
#include <thread>
#include <vector>

#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/options.hpp"

namespace coop::runtime {
namespace {

// A reader that hands out what the test queued, and can be told its lock timed out.
struct FakeReader {
  using Message = msg::JointTorqueCommandMsg;
  std::deque<Message> queue;
  int lock_timeouts = 0;
  dds::TakeStatus take(Message& m) {
    if (lock_timeouts > 0) {
      --lock_timeouts;
      return dds::TakeStatus::kLockTimeout;
    }
    if (queue.empty()) {
      return dds::TakeStatus::kNoSample;
    }
    m = queue.front();
    queue.pop_front();
    return dds::TakeStatus::kTaken;
  }
  void send(std::uint64_t step, double torque = 0.1) {
    Message m;
    codec::encodeCommand({Vec3::Constant(torque), step, AgentStepStatus::kOk}, 0, m);
    m.header().sequence(step);
    queue.push_back(m);
  }
};

using Inbox = LockstepInbox<FakeReader, codec::Command>;

TEST(LockstepInbox, TellsNoSampleFromALockTimeout) {
  FakeReader r;
  Inbox inbox(r, codec::decodeCommand, "command");
  EXPECT_EQ(inbox.poll(0), StepInput::kNotYet);
  r.lock_timeouts = 1;
  r.send(0);
  EXPECT_EQ(inbox.poll(0), StepInput::kBusy) << "a timed-out lock is not an empty reader";
  EXPECT_EQ(inbox.poll(0), StepInput::kReady) << "the sample is still there after the timeout";
  EXPECT_EQ(inbox.value().for_step, 0u);
}

TEST(LockstepInbox, SkipsOlderStepsAndStaysReadyUntilConsumed) {
  FakeReader r;
  Inbox inbox(r, codec::decodeCommand, "command");
  r.send(3, 0.3);
  r.send(4, 0.4);
  r.send(5, 0.5);
  EXPECT_EQ(inbox.poll(4), StepInput::kReady);
  EXPECT_EQ(inbox.value().torque.x(), 0.4);
  EXPECT_EQ(inbox.poll(4), StepInput::kReady);
  inbox.consume();
  EXPECT_EQ(inbox.poll(5), StepInput::kReady);
  EXPECT_EQ(inbox.value().torque.x(), 0.5);
}

TEST(LockstepInbox, NamesAStepThatCameOutOfOrder) {
  FakeReader r;
  Inbox inbox(r, codec::decodeCommand, "simulator: command of agent 2");
  r.send(7);
  const StepInput in = inbox.poll(6);
  EXPECT_EQ(in, StepInput::kOutOfOrder);
  EXPECT_TRUE(isFault(in));
  EXPECT_EQ(inbox.describe(in, 6),
            "simulator: command of agent 2: received step 7 while waiting for step 6");
}

TEST(LockstepInbox, RefusesAMalformedSampleNamingTopicAndStep) {
  FakeReader r;
  Inbox inbox(r, codec::decodeCommand, "simulator: command of agent 1");
  r.send(2);
  r.queue.back().torque()[1] = std::nan("");
  const StepInput in = inbox.poll(2);
  EXPECT_EQ(in, StepInput::kMalformed);
  EXPECT_NE(inbox.describe(in, 2).find("command of agent 1 at step 2: a non-finite"),
            std::string::npos)
      << inbox.describe(in, 2);
}

TEST(EventPump, RunsEveryStepOnceInOrderWhateverThreadDelivers) {
  constexpr std::uint64_t kSteps = 20000;
  std::atomic<std::uint64_t> delivered{0};
  std::atomic<std::uint64_t> next{0};
  std::atomic<bool> out_of_order{false};
  std::atomic<int> inside{0};
  std::atomic<bool> reentered{false};
  EventPump pump(
      [&] {
        if (inside.fetch_add(1) != 0) {
          reentered = true;
        }
        Advance a = Advance::kWaiting;
        if (next < delivered) {
          out_of_order = out_of_order || next >= kSteps;
          ++next;
          a = Advance::kStepped;
        }
        inside.fetch_sub(1);
        return a;
      },
      [&] { return next >= kSteps; });
  // Two delivering threads, as two readers' receive threads would be.
  auto deliver = [&] {
    for (std::uint64_t k = 0; k < kSteps / 2; ++k) {
      delivered.fetch_add(1);
      pump.notify();
    }
  };
  std::thread a(deliver), b(deliver);
  pump.runUntil({[&] { return next.load(); }, [] { return std::string(); },
                 [] { return std::string("test"); }},
                10.0, nullptr, 0.5);  // a long poll: only deliveries can finish in time
  a.join();
  b.join();
  EXPECT_EQ(next.load(), kSteps);
  EXPECT_FALSE(reentered.load()) << "the pump re-entered itself";
  EXPECT_FALSE(out_of_order.load());
}

TEST(EventPump, ReportsAFailureWithTheNodesReason) {
  EventPump pump([] { return Advance::kFailed; }, [] { return false; });
  try {
    pump.runUntil({[] { return std::uint64_t{0}; }, [] { return std::string("bad sample"); },
                   [] { return std::string("waiting"); }},
                  5.0, nullptr);
    FAIL() << "no failure reported";
  } catch (const RuntimeError& e) {
    EXPECT_STREQ(e.what(), "bad sample");
  }
}

TEST(EventPump, ATimeoutNamesWhatItWaitsFor) {
  EventPump pump([] { return Advance::kWaiting; }, [] { return false; });
  try {
    pump.runUntil({[] { return std::uint64_t{0}; }, [] { return std::string(); },
                   [] { return std::string("agent 2: waiting for step 5"); }},
                  0.05, nullptr, 0.005);
    FAIL() << "no timeout reported";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("agent 2: waiting for step 5: nothing came within"),
              std::string::npos)
        << e.what();
  }
}

TEST(EventPump, NoDeliveryReachesAClosedPump) {
  std::atomic<int> calls{0};
  EventPump pump(
      [&] {
        ++calls;
        return Advance::kWaiting;
      },
      [] { return false; });
  auto notify = pump.notifier();
  notify();
  EXPECT_EQ(calls.load(), 1);
  pump.close();
  notify();
  EXPECT_EQ(calls.load(), 1);
}

}  // namespace
}  // namespace coop::runtime

#pragma once
// An agent's real-time driver: a periodic thread on the simulator's schedule that answers step
// k's state within step k. Each input is kept or refused as it is taken (a refused sample is
// counted and the last good value stays); without fresh states the arm gets its safe action;
// the simulator and the other agents are watched for losses (docs/faults.md).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/sim/delay_line.hpp"
#include "coop/runtime/agent_step.hpp"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/peer_watch.hpp"

namespace coop::runtime {

class AgentRealTime {
 public:
  explicit AgentRealTime(AgentStep& step);
  /// Until the simulator's last step, or RuntimeError when the simulator is lost or a step's
  /// output is not finite.
  nlohmann::json run();

 private:
  void prepareAgentWatch();
  void drainSideInputs() noexcept;
  void releaseInjected(std::size_t channel, double now_s) noexcept;
  bool awaitState(std::uint64_t k, double until_s) noexcept;
  void keepState(const codec::AgentInputs& in, double now_s) noexcept;
  bool stateInRange(const msg::Header& h, double now_s) const noexcept;
  template <typename Reader>
  bool accepted(Reader& reader, codec::Decoded decoded, const msg::Header& h,
                std::size_t sender) noexcept;
  bool simulatorLost(std::uint64_t k) noexcept;
  void watchAgents(std::uint64_t k) noexcept;
  void dieOnItsFault(std::uint64_t k) noexcept;
  nlohmann::json agentLossReport() const;
  std::string describeSimulatorLoss() const;
  void period(std::uint64_t k, double wait_until_s) noexcept;
  void heldSamplePeriod(std::uint64_t k, double wait_until_s) noexcept;
  void sendSafeAction(std::uint64_t k) noexcept;
  void recordPeriod(double woke_s) noexcept;
  nlohmann::json report() const;

  AgentStep& a_;
  msg::AgentStateMsg state_msg_;
  msg::ReferenceStateMsg neighbour_msg_;
  AgentMeasurement measurement_;
  codec::AgentInputs state_in_;      // sized once for the run's arm: what a state decodes into
  std::uint64_t rejected_ = 0;       // samples the codec refused
  std::int64_t newest_state_ = -1;   // the newest state's step taken
  double newest_published_s_ = 0.0;  // its wall stamp [s, CLOCK_REALTIME]
  double step0_s_ = 1e300;           // when the simulator's step 0 was published [s, monotonic]
  bool schedule_moved_ = false;      // step0_s_ moved earlier since the timer was set
  std::int64_t handled_ = -1;        // the newest state's step computed
  std::uint64_t since_state_ = 0;    // periods without a fresh state
  dds::SampleStats jitter_;
  dds::SampleStats compute_;
  std::uint64_t overruns_ = 0;
  std::uint64_t safe_periods_ = 0;
  std::uint64_t answered_in_period_ = 0;  // periods whose own state was computed in time
  std::uint64_t late_states_ = 0;         // states that came after the period's wait
  std::uint64_t period_ = 0;              // the period running
  std::uint64_t states_ahead_ = 0;        // states too far ahead of it, set aside
  double stale_s_ = 0.0;                  // the stale limit: the safe action from this age on
  PeerWatch simulator_;                   // its states: the simulator lost (docs/faults.md)
  // Every other agent, as the simulator's word in each state says (docs/faults_model.md). An
  // agent lost stops carrying in this agent's load share; reported present again, it is back.
  struct WatchedAgent {
    ReportedLoss watch;
    LossRecord record;
  };
  std::vector<WatchedAgent> agents_watched_;  // per agent index; this one's unused
  codec::TeamLoss team_loss_;                 // from the newest state taken
  std::int64_t own_fault_step_ = -1;          // the scenario kills this agent here
  // realtime.injected_delay: each neighbour's samples held for their wall-clock delay.
  struct HeldReference {
    NeighbourSample sample;
    std::int64_t step = -1;
    double received_s = 0.0;  // taken from the reader [s since origin_s_]
  };
  std::vector<DelayLine<HeldReference>> injected_;  // per neighbour; empty without a delay
  std::vector<std::int64_t> released_;              // the newest step passed on, per neighbour
  std::uint64_t injected_overflow_ = 0;             // samples refused by a full line
  dds::SampleStats injected_hold_ms_;               // how long each was held [ms]
  double origin_s_ = 0.0;                           // the delays' time origin [s, monotonic]
};

}  // namespace coop::runtime

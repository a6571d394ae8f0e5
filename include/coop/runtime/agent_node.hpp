#pragma once
// An agent node: one arm's controller (admittance, load distribution, NTSM) between its inputs
// and its command. In lockstep it is event driven; in real time a periodic thread that answers
// step k's state within step k, and sends its safe action when states stop coming.

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/model/phantom_omni.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/core/sim/delay_line.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/timing.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/event_pump.hpp"
#include "coop/runtime/inbox.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/peer_watch.hpp"
#include "coop/runtime/scheduling.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

class AgentNode {
 public:
  /// Agent `agent` (0-based). Throws RuntimeError when the scenario has no such agent.
  AgentNode(const Scenario& s, const Options& o, std::size_t agent);
  void connect();
  nlohmann::json run();

 private:
  using StateReader = dds::Reader<msg::AgentStateMsgPubSubType>;
  using NeighbourReader = dds::Reader<msg::ReferenceStateMsgPubSubType>;

  void publish(std::uint64_t k, const AgentMeasurement& m, const Vec3& torque,
               AgentStepStatus status) noexcept;
  void stepAndPublish(std::uint64_t k, const AgentMeasurement& m) noexcept;
  void lingerForReaders();

  // Lockstep.
  Advance lockstepAdvance() noexcept;
  StepInput takeNeighbours(std::uint64_t k) noexcept;
  nlohmann::json runLockstep();

  // Real time.
  void drainSideInputs() noexcept;
  void releaseInjected(std::size_t channel, double now_s) noexcept;
  bool awaitState(std::uint64_t k, double until_s) noexcept;
  bool stateInRange(const msg::Header& h, double now_s) const noexcept;
  template <typename Reader>
  bool accepted(Reader& reader, codec::Decoded decoded, const msg::Header& h,
                std::size_t sender) noexcept;
  bool simulatorLost(std::uint64_t k) noexcept;
  void prepareAgentWatch();
  void watchAgents(std::uint64_t k) noexcept;
  void dieOnItsFault(std::uint64_t k) noexcept;
  Vec3 rejoinBlend(std::uint64_t k, const AgentMeasurement& m, const Vec3& torque) const noexcept;
  nlohmann::json agentLossReport() const;
  std::string describeSimulatorLoss() const;
  void realTimePeriod(std::uint64_t k, double wait_until_s) noexcept;
  void heldSamplePeriod(std::uint64_t k, double wait_until_s) noexcept;
  void recordPeriod(double woke_s) noexcept;
  nlohmann::json runRealTime();

  const Scenario& s_;
  Options o_;
  std::size_t i_;
  std::size_t n_;
  std::string me_;
  Topology topology_;
  CommunicationGraph graph_;
  PhantomOmni nominal_;
  AgentSide side_;
  NodeScheduling scheduling_;
  dds::Participant participant_;
  NodeEndpoints endpoints_;
  StateReader state_;
  std::vector<NeighbourReader> neighbours_;
  dds::Writer<msg::ReferenceStateMsgPubSubType> reference_;
  dds::Writer<msg::JointTorqueCommandMsgPubSubType> command_;
  dds::Writer<msg::RecorderProgressMsgPubSubType> ready_;

  std::size_t total_;
  msg::ReferenceStateMsg reference_msg_;
  msg::JointTorqueCommandMsg command_msg_;
  AgentRecord record_;
  CartesianState desired_object_;  // from the state, when it hears the leader
  Wrench wrench_value_ = Wrench::Zero();
  dds::SampleStats state_latency_;  // state written by the simulator -> taken here [us]
  std::uint64_t rejected_ = 0;      // real time: samples the codec refused

  // Lockstep.
  LockstepInbox<StateReader, codec::AgentInputs> state_inbox_;
  std::vector<LockstepInbox<NeighbourReader, NeighbourSample>> neighbour_inbox_;
  std::vector<std::int64_t> newest_;  // newest step heard per neighbour
  std::atomic<std::size_t> next_{0};  // the step to compute
  std::string fault_;

  // Real time.
  msg::AgentStateMsg state_msg_;
  msg::ReferenceStateMsg neighbour_msg_;
  AgentMeasurement measurement_;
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
  // Real time: every other agent, as the simulator's word in each state says
  // (docs/faults_model.md). An agent lost stops carrying in this agent's load share; reported
  // present again, it is back.
  struct WatchedAgent {
    ReportedLoss watch;
    LossRecord record;
  };
  std::vector<WatchedAgent> agents_watched_;  // per agent index; this one's unused
  codec::TeamLoss team_loss_;                 // from the newest state taken
  std::int64_t own_fault_step_ = -1;          // the scenario kills this agent here
  std::int64_t rejoined_at_ = -1;             // --rejoin: the first step after it
  std::int64_t rejoin_ramp_steps_ = 0;        // its torque blend to the controller's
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

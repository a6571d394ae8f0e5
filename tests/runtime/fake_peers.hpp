#pragma once
// Fake peers for one real node under test, in the style of Fast DDS's blackbox tests: a fake
// simulator around an agent node, fake agents (and the recorder's part) around a simulator
// node. Each is built from the run's options (profile set, hence transport), waits for its
// matches and the node's ready, and sends what a step carries with sendStep(k), or a sample
// the test has spoiled.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "../middleware/loopback_support.hpp"
#include "coop/core/run/loop_sides.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/codec.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/options.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime::test {

/// Plays the simulator and the recorder around agent `agent`.
class FakeSimulator {
 public:
  FakeSimulator(const Scenario& s, const Options& o, std::size_t agent)
      : s_(s),
        agent_(agent),
        topology_(s, o.mode, o.topic_prefix),
        peer_(o.domain, nodeProfiles(s, o, o.profiles.identity)),
        state_(peer_.writer<msg::AgentStateMsgPubSubType>(name(TopicKind::kState))),
        ready_(peer_.reader<msg::RecorderProgressMsgPubSubType>(name(TopicKind::kReady))),
        plant_(s) {
    plant_.beginStep(0);  // a plausible state: the arm at rest on its first grasp
    // Every reader the agent waits for, as the topology gives them: the hearers' of its
    // reference and the simulator's of its command.
    for (int r = 0; r < topology_.awaitedReaders(TopicKind::kReference, agent); ++r) {
      reference_.push_back(
          peer_.reader<msg::ReferenceStateMsgPubSubType>(name(TopicKind::kReference)));
    }
    for (int r = 0; r < topology_.awaitedReaders(TopicKind::kCommand, agent); ++r) {
      command_.push_back(
          peer_.reader<msg::JointTorqueCommandMsgPubSubType>(name(TopicKind::kCommand)));
    }
  }

  /// Both sides of every match made and the agent ready, as the simulator waits.
  bool waitReady(double timeout_s = 20.0) {
    return dds::test::waitUntil([&] { return state_.matched() >= 1 && ready_.waitForData(0.01); },
                                timeout_s);
  }

  /// Step k's state, with the desired object for an agent that hears the leader; `spoil` may
  /// change it first.
  void sendStep(std::uint64_t k, const std::function<void(msg::AgentStateMsg&)>& spoil = {}) {
    const double t = stepTime(s_, static_cast<std::size_t>(k));
    msg::AgentStateMsg m;
    codec::stamp(m.header(), agent_, k, t, msg::FRAME_WORLD);
    codec::TeamLoss team;  // every agent present
    team.count = static_cast<std::uint32_t>(s_.agentCount());
    const bool hears_leader = topology_.stateCarriesDesired(agent_);
    codec::encodeState(plant_.measurement(agent_), Vec3::Zero(), Wrench::Zero(),
                       hears_leader ? &plant_.desiredObject() : nullptr, team, m);
    if (spoil) {
      spoil(m);
    }
    state_.write(m);
  }

  /// The next command the agent sent, waiting up to timeout_s.
  bool takeCommand(codec::Command& c, double timeout_s = 5.0) {
    msg::JointTorqueCommandMsg m;
    const bool got = dds::test::waitUntil(
        [&] { return command_[0].take(m) == dds::TakeStatus::kTaken; }, timeout_s);
    return got && codec::decodeCommand(m, c) == codec::Decoded::kOk;
  }

  /// The gravity compensation the agent's safe action should send [N m].
  Vec3 safeTorque() const { return plant_.safeTorque(agent_); }

 private:
  std::string name(TopicKind kind) const { return topology_.name(kind, agent_); }

  const Scenario& s_;
  std::size_t agent_;
  Topology topology_;
  dds::Participant peer_;
  dds::Writer<msg::AgentStateMsgPubSubType> state_;
  dds::Reader<msg::RecorderProgressMsgPubSubType> ready_;
  std::vector<dds::Reader<msg::ReferenceStateMsgPubSubType>> reference_;
  std::vector<dds::Reader<msg::JointTorqueCommandMsgPubSubType>> command_;
  PlantSide plant_;
};

/// Plays every agent and the recorder around a simulator node: answers each state with a
/// command through `answer` (which may stay silent or spoil it), and keeps the recorder's
/// progress going.
class FakeAgents {
 public:
  /// Returns false to send nothing; may change the command.
  using Answer =
      std::function<bool(std::size_t agent, std::uint64_t k, msg::JointTorqueCommandMsg& command)>;

  FakeAgents(const Scenario& s, const Options& o)
      : n_(s.agentCount()),
        digest_(scenarioDigest(s)),
        topology_(s, o.mode, o.topic_prefix),
        peer_(o.domain, nodeProfiles(s, o, o.profiles.identity)) {
    // Every reader and writer the simulator waits for, as many as the topology says: the
    // states' readers (the agent's) and a ready writer per node.
    states_per_agent_ = static_cast<std::size_t>(topology_.awaitedReaders(TopicKind::kState));
    for (std::size_t i = 0; i < n_; ++i) {
      for (std::size_t r = 0; r < states_per_agent_; ++r) {
        state_.push_back(
            peer_.reader<msg::AgentStateMsgPubSubType>(topology_.name(TopicKind::kState, i)));
      }
      command_.push_back(peer_.writer<msg::JointTorqueCommandMsgPubSubType>(
          topology_.name(TopicKind::kCommand, i)));
    }
    for (int w = 0; w < topology_.awaitedWriters(TopicKind::kReady); ++w) {
      ready_.push_back(
          peer_.writer<msg::RecorderProgressMsgPubSubType>(topology_.name(TopicKind::kReady)));
    }
    status_.push_back(
        peer_.reader<msg::PlantStatusMsgPubSubType>(topology_.name(TopicKind::kPlantStatus)));
    progress_.push_back(peer_.writer<msg::RecorderProgressMsgPubSubType>(
        topology_.name(TopicKind::kRecorderProgress)));
  }

  /// Says ready for every node id until the simulator's first state comes, then answers each
  /// state until `steps` have gone by or `timeout_s`.
  void serve(std::uint64_t steps, const Answer& answer, double timeout_s = 30.0) {
    msg::RecorderProgressMsg ready;
    ready.scenario_digest(digest_);
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!state_[0].waitForData(0.005) && std::chrono::steady_clock::now() < deadline) {
      for (std::size_t id = 0; id <= n_; ++id) {
        codec::stamp(ready.header(), id, 0, 0.0, msg::FRAME_WORLD);
        ready_[id].write(ready);
      }
    }
    std::uint64_t last = 0;
    while (last + 1 < steps && std::chrono::steady_clock::now() < deadline) {
      for (std::size_t i = 0; i < n_; ++i) {
        msg::AgentStateMsg m;
        while (state_[states_per_agent_ * i].take(m) == dds::TakeStatus::kTaken) {
          const std::uint64_t k = m.header().sequence();
          last = std::max(last, k);
          msg::JointTorqueCommandMsg c;
          codec::stamp(c.header(), i, k, 0.0, msg::FRAME_AGENT_BASE);
          codec::encodeCommand({Vec3::Zero(), k, AgentStepStatus::kOk}, i, c);
          if (answer(i, k, c)) {
            command_[i].write(c);
          }
        }
      }
      state_[states_per_agent_ * (n_ - 1)].waitForData(0.0002);
    }
  }

 private:
  std::size_t n_;
  std::uint64_t digest_;  // of the scenario they say they loaded
  Topology topology_;
  std::size_t states_per_agent_ = 0;
  dds::Participant peer_;
  std::vector<dds::Reader<msg::AgentStateMsgPubSubType>> state_;
  std::vector<dds::Writer<msg::JointTorqueCommandMsgPubSubType>> command_;
  std::vector<dds::Reader<msg::PlantStatusMsgPubSubType>> status_;
  std::vector<dds::Writer<msg::RecorderProgressMsgPubSubType>> progress_;
  std::vector<dds::Writer<msg::RecorderProgressMsgPubSubType>> ready_;
};

}  // namespace coop::runtime::test

#pragma once
// The period's topology, declared once (kTopicTable in topology.cpp): each kind of topic, its
// IDL type, the nodes that write it and the nodes that read it, whether discovery waits for
// each reader, and whether a reader's arrivals must wake its node's thread or the node may
// poll. The nodes make their endpoints from it, discovery's match checks and their messages
// come from it, the test fakes play its roles, and docs/runtime.md's topic table is printed
// from it (tests/runtime/test_topology.cpp compares the two).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "coop/core/control/communication_graph.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/msg/agentPubSubTypes.h"
#include "coop/msg/objectPubSubTypes.h"
#include "coop/msg/plantPubSubTypes.h"
#include "coop/runtime/options.hpp"

namespace coop::runtime {

enum class Role : std::uint8_t { kSimulator, kAgent, kRecorder };

enum class TopicKind : std::uint8_t {
  kState,
  kExternalWrench,
  kReference,
  kCommand,
  kObjectDesired,
  kObjectState,
  kPlantStatus,
  kReady,
  kRecorderProgress,
};

/// The nodes of a role at one end of a topic. "The agent" of a per-agent topic agent_i/... is
/// agent i.
enum class Party : std::uint8_t {
  kTheNode,     // the role's one node: the simulator, the recorder
  kTheAgent,    // agent i
  kEveryAgent,  // every agent
  kHearers,     // the agents j that hear agent i (a_ji > 0)
  kLeaders,     // the agents that hear the leader (b_j > 0): their state carries it
  kMayOrphan,   // real time: agents off the leader with neighbours, given it for an orphan
};

/// When a reader's arrivals wake its node's thread. A reader that is never woken polls its
/// history and gets no data-available callback.
enum class Wake : std::uint8_t {
  kAlways,      // the thread waits on this reader in both modes
  kInLockstep,  // lockstep's event pump waits on every input; real time polls it
  kNever,
};

/// One node of a run: its role, and for an agent its index (0-based).
struct NodeId {
  Role role;
  std::size_t agent = 0;
};

/// The IDL type of each kind, for the nodes' typed endpoints.
template <TopicKind K>
struct TopicType;
template <>
struct TopicType<TopicKind::kState> {
  using PubSub = msg::AgentStateMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kExternalWrench> {
  using PubSub = msg::ExternalWrenchMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kReference> {
  using PubSub = msg::ReferenceStateMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kCommand> {
  using PubSub = msg::JointTorqueCommandMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kObjectDesired> {
  using PubSub = msg::ObjectStateMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kObjectState> {
  using PubSub = msg::ObjectStateMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kPlantStatus> {
  using PubSub = msg::PlantStatusMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kReady> {
  using PubSub = msg::RecorderProgressMsgPubSubType;
};
template <>
struct TopicType<TopicKind::kRecorderProgress> {
  using PubSub = msg::RecorderProgressMsgPubSubType;
};
template <TopicKind K>
using PubSubOf = typename TopicType<K>::PubSub;

/// A row of the table: who writes and who reads one kind of topic.
struct TopicRule {
  struct End {
    Role role;
    Party party;
    Wake wake = Wake::kNever;  // readers only
    bool awaited = true;       // discovery waits for this end's match
  };
  TopicKind kind;
  const char* name;     // after the prefix, behind agent_i/ on a per-agent topic
  bool per_agent;       // one topic per agent
  const char* type;     // the IDL type (coop::msg::...)
  const char* content;  // what it carries, for the docs
  const char* words;    // the topic in messages: "agent 2's <words>" or "the <words>"
  std::vector<End> writers;
  std::vector<End> readers;
};

/// Every kind, in the docs' order.
const std::vector<TopicRule>& topicTable();
const TopicRule& ruleOf(TopicKind kind);

/// A topic's name: prefix/agent_<agent+1>/name, or prefix/name for a shared topic.
std::string topicName(const std::string& prefix, TopicKind kind, std::size_t agent = 0);

/// The table applied to one run: its agents, graph, mode and topic prefix.
class Topology {
 public:
  Topology(const Scenario& s, Mode mode, std::string prefix);

  /// The topic's name: prefix/agent_<i+1>/name, or prefix/name for a shared topic.
  std::string name(TopicKind kind, std::size_t agent = 0) const;
  /// The topic agents i (0 for a shared topic) whose `kind` topic `node` reads as `party`.
  std::vector<std::size_t> readsAs(NodeId node, TopicKind kind, Party party) const;
  /// True when `node` writes topic `kind` of agent `agent`.
  bool writes(NodeId node, TopicKind kind, std::size_t agent = 0) const;
  /// When `node`'s reader of `kind` wakes it in this run's mode.
  bool wakes(NodeId node, TopicKind kind, Party party) const;
  /// Whether discovery waits for the writers of `node`'s reader of `kind` as `party`.
  bool awaits(NodeId node, TopicKind kind, Party party) const;
  /// The readers (writers) discovery waits for on topic `kind` of agent `agent`.
  int awaitedReaders(TopicKind kind, std::size_t agent = 0) const;
  int awaitedWriters(TopicKind kind, std::size_t agent = 0) const;
  /// Whether agent `agent`'s state carries the leader's desired object: the agent hears the
  /// leader (b_i > 0) or, in real time, may be orphaned and hear it then.
  bool stateCarriesDesired(std::size_t agent) const;
  /// "agent 2's reference" or "the desired object", for messages.
  std::string topicText(TopicKind kind, std::size_t agent = 0) const;
  /// The awaited readers (writers) in words: "agent 1 and the recorder".
  std::string readersText(TopicKind kind, std::size_t agent = 0) const;
  std::string writersText(TopicKind kind, std::size_t agent = 0) const;

 private:
  bool inParty(NodeId node, Party party, std::size_t topic_agent) const;
  bool present(const TopicRule::End& end) const;
  int partySize(const TopicRule::End& end, std::size_t topic_agent) const;
  std::string endsText(const std::vector<TopicRule::End>& ends, std::size_t agent) const;

  std::size_t n_;
  CommunicationGraph graph_;
  Mode mode_;
  bool orphan_hears_leader_;
  std::string prefix_;
};

/// The docs' topic table (docs/runtime.md), in Markdown.
std::string topicTableMarkdown();

}  // namespace coop::runtime

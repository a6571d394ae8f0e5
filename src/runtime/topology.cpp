#include "coop/runtime/topology.hpp"

#include <algorithm>
#include <stdexcept>

namespace coop::runtime {
namespace {

using End = TopicRule::End;

// The one declaration of the period's topics. Wake: the agent's thread waits on its state and
// the simulator's on the commands in both modes; lockstep's event pumps wait on every input
// they step on; the rest is polled. An agent learns of the others' losses from its state (the
// simulator's word), not by reading every other agent's reference, and takes its tip's wrench
// and the leader's desired object from the state too: one sample a period wakes it. The
// recorder has each agent's command, with its reference's position, from the plant status.
const std::vector<TopicRule> kTopicTable = {
    {TopicKind::kState,
     "state",
     true,
     "AgentStateMsg",
     "tip pose, twist, accel; joint state; the tip's wrench h_ei; the leader's desired object "
     "for an agent that hears it; every agent's loss status",
     "state",
     {{Role::kSimulator, Party::kTheNode}},
     {{Role::kAgent, Party::kTheAgent, Wake::kAlways}}},
    {TopicKind::kExternalWrench,
     "external_wrench",
     true,
     "ExternalWrenchMsg",
     "h_ei, written while a reader listens; the agents take it from their state",
     "external wrench",
     {{Role::kSimulator, Party::kTheNode}},
     {}},
    {TopicKind::kReference,
     "reference",
     true,
     "ReferenceStateMsg",
     "X_ri and the measured X_i, written while a reader listens",
     "reference",
     {{Role::kAgent, Party::kTheAgent}},
     {{Role::kAgent, Party::kHearers, Wake::kInLockstep}}},
    {TopicKind::kCommand,
     "command",
     true,
     "JointTorqueCommandMsg",
     "joint torques, the state they answer, ok or safe action, the reference's position",
     "command",
     {{Role::kAgent, Party::kTheAgent}},
     {{Role::kSimulator, Party::kTheNode, Wake::kAlways}}},
    {TopicKind::kObjectDesired,
     "object/desired",
     false,
     "ObjectStateMsg",
     "the leader's desired object, written while a reader listens; the agents take it from "
     "their state",
     "desired object",
     {{Role::kSimulator, Party::kTheNode}},
     {}},
    {TopicKind::kObjectState,
     "object/state",
     false,
     "ObjectStateMsg",
     "the true object, written while a reader listens",
     "true object",
     {{Role::kSimulator, Party::kTheNode}},
     {}},
    {TopicKind::kPlantStatus,
     "plant/status",
     false,
     "PlantStatusMsg",
     "grasp and internal forces, applied torques, the tips' positions, each agent's command as "
     "the simulator held it",
     "plant status",
     {{Role::kSimulator, Party::kTheNode}},
     {{Role::kRecorder, Party::kTheNode, Wake::kAlways}}},
    {TopicKind::kReady,
     "ready",
     false,
     "RecorderProgressMsg",
     "each node's scenario digest, before step 0",
     "ready samples",
     {{Role::kAgent, Party::kEveryAgent}, {Role::kRecorder, Party::kTheNode}},
     {{Role::kSimulator, Party::kTheNode, Wake::kAlways}}},
    {TopicKind::kRecorderProgress,
     "recorder/progress",
     false,
     "RecorderProgressMsg",
     "steps recorded in lockstep, a heartbeat in real time",
     "recorder's progress",
     {{Role::kRecorder, Party::kTheNode}},
     {{Role::kSimulator, Party::kTheNode, Wake::kInLockstep}}},
};

const char* roleText(Role r) {
  switch (r) {
    case Role::kSimulator:
      return "the simulator";
    case Role::kAgent:
      return "agents";
    case Role::kRecorder:
      return "the recorder";
  }
  return "?";
}

// The docs' words for one end; i stands for the topic's agent.
std::string partyDocText(const End& e) {
  switch (e.party) {
    case Party::kTheNode:
      return e.role == Role::kSimulator ? "simulator" : "recorder";
    case Party::kTheAgent:
      return "agent i";
    case Party::kEveryAgent:
      return "every agent";
    case Party::kHearers:
      return "agents that hear i";
    case Party::kLeaders:
      return "agents with b_i > 0";
    case Party::kMayOrphan:
      return "(real time) agents that may be orphaned";
  }
  return "?";
}

const char* wakeDocText(Wake w) {
  switch (w) {
    case Wake::kAlways:
      return "wakes";
    case Wake::kInLockstep:
      return "wakes in lockstep";
    case Wake::kNever:
      return "polled";
  }
  return "?";
}

}  // namespace

const std::vector<TopicRule>& topicTable() {
  return kTopicTable;
}

const TopicRule& ruleOf(TopicKind kind) {
  for (const TopicRule& r : kTopicTable) {
    if (r.kind == kind) {
      return r;
    }
  }
  throw std::logic_error("topic kind missing from the topology table");
}

Topology::Topology(const Scenario& s, Mode mode, std::string prefix)
    : n_(s.agentCount()),
      graph_(s.adjacency, s.leader),
      mode_(mode),
      orphan_hears_leader_(s.faults.rule.orphan_hears_leader),
      prefix_(std::move(prefix)) {}

std::string topicName(const std::string& prefix, TopicKind kind, std::size_t agent) {
  const TopicRule& r = ruleOf(kind);
  return r.per_agent ? prefix + "/agent_" + std::to_string(agent + 1) + "/" + r.name
                     : prefix + "/" + r.name;
}

std::string Topology::name(TopicKind kind, std::size_t agent) const {
  return topicName(prefix_, kind, agent);
}

bool Topology::present(const End& end) const {
  return mode_ == Mode::kRealTime || end.party != Party::kMayOrphan;
}

bool Topology::stateCarriesDesired(std::size_t agent) const {
  const NodeId node{Role::kAgent, agent};
  return inParty(node, Party::kLeaders, agent) ||
         (mode_ == Mode::kRealTime && inParty(node, Party::kMayOrphan, agent));
}

// Whether `node` is in `party` of a topic of agent `i` (0 for a shared topic).
bool Topology::inParty(NodeId node, Party party, std::size_t i) const {
  const std::size_t j = node.agent;
  switch (party) {
    case Party::kTheNode:
      return node.role != Role::kAgent;
    case Party::kTheAgent:
      return j == i;
    case Party::kEveryAgent:
      return true;
    case Party::kHearers:
      return graph_.adjacency(j, i) > 0.0;
    case Party::kLeaders:
      return graph_.leader(j) > 0.0;
    case Party::kMayOrphan:
      return orphan_hears_leader_ && graph_.leader(j) <= 0.0 && !graph_.neighbours(j).empty();
  }
  return false;
}

std::vector<std::size_t> Topology::readsAs(NodeId node, TopicKind kind, Party party) const {
  const TopicRule& r = ruleOf(kind);
  std::vector<std::size_t> topics;
  for (const End& e : r.readers) {
    if (e.role != node.role || e.party != party || !present(e)) {
      continue;
    }
    for (std::size_t i = 0; i < (r.per_agent ? n_ : 1); ++i) {
      if (inParty(node, party, i)) {
        topics.push_back(i);
      }
    }
  }
  return topics;
}

bool Topology::writes(NodeId node, TopicKind kind, std::size_t agent) const {
  const std::vector<End>& ends = ruleOf(kind).writers;
  return std::any_of(ends.begin(), ends.end(), [&](const End& e) {
    return e.role == node.role && inParty(node, e.party, agent);
  });
}

bool Topology::wakes(NodeId node, TopicKind kind, Party party) const {
  for (const End& e : ruleOf(kind).readers) {
    if (e.role == node.role && e.party == party) {
      return e.wake == Wake::kAlways || (e.wake == Wake::kInLockstep && mode_ == Mode::kLockstep);
    }
  }
  return false;
}

bool Topology::awaits(NodeId node, TopicKind kind, Party party) const {
  for (const End& e : ruleOf(kind).readers) {
    if (e.role == node.role && e.party == party) {
      return e.awaited;
    }
  }
  return false;
}

int Topology::partySize(const End& end, std::size_t topic_agent) const {
  if (end.role != Role::kAgent) {
    return 1;
  }
  int count = 0;
  for (std::size_t j = 0; j < n_; ++j) {
    count += inParty({Role::kAgent, j}, end.party, topic_agent) ? 1 : 0;
  }
  return count;
}

int Topology::awaitedReaders(TopicKind kind, std::size_t agent) const {
  int count = 0;
  for (const End& e : ruleOf(kind).readers) {
    count += e.awaited && present(e) ? partySize(e, agent) : 0;
  }
  return count;
}

int Topology::awaitedWriters(TopicKind kind, std::size_t agent) const {
  int count = 0;
  for (const End& e : ruleOf(kind).writers) {
    count += partySize(e, agent);
  }
  return count;
}

std::string Topology::topicText(TopicKind kind, std::size_t agent) const {
  const TopicRule& r = ruleOf(kind);
  return r.per_agent ? "agent " + std::to_string(agent + 1) + "'s " + r.words
                     : std::string("the ") + r.words;
}

// The awaited ends that exist in this run, in words, with the agents named.
std::string Topology::endsText(const std::vector<End>& ends, std::size_t agent) const {
  std::vector<std::string> parts;
  for (const End& e : ends) {
    if (!e.awaited || !present(e) || partySize(e, agent) == 0) {
      continue;
    }
    if (e.role != Role::kAgent) {
      parts.push_back(roleText(e.role));
    } else if (e.party == Party::kTheAgent) {
      parts.push_back("agent " + std::to_string(agent + 1));
    } else {
      std::string list;
      for (std::size_t j = 0; j < n_; ++j) {
        list += inParty({Role::kAgent, j}, e.party, agent) ? " " + std::to_string(j + 1) : "";
      }
      parts.push_back("agents" + list);
    }
  }
  std::string text;
  for (std::size_t p = 0; p < parts.size(); ++p) {
    text += (p == 0 ? "" : p + 1 == parts.size() ? " and " : ", ") + parts[p];
  }
  return text.empty() ? "none" : text;
}

std::string Topology::readersText(TopicKind kind, std::size_t agent) const {
  return endsText(ruleOf(kind).readers, agent);
}

std::string Topology::writersText(TopicKind kind, std::size_t agent) const {
  return endsText(ruleOf(kind).writers, agent);
}

std::string topicTableMarkdown() {
  std::string md = "| topic | type | writers | readers |\n| --- | --- | --- | --- |\n";
  const auto ends = [](const std::vector<End>& list, bool readers) {
    std::string text;
    for (const End& e : list) {
      text += (text.empty() ? "" : "; ") + partyDocText(e);
      text += readers ? std::string(" (") + wakeDocText(e.wake) + ")" : "";
    }
    return text.empty() ? std::string("(monitoring)") : text;
  };
  for (const TopicRule& r : kTopicTable) {
    md += std::string("| `coop/") + (r.per_agent ? "agent_i/" : "") + r.name + "` | `" + r.type +
          "` (" + r.content + ") | " + ends(r.writers, false) + " | " + ends(r.readers, true) +
          " |\n";
  }
  return md;
}

}  // namespace coop::runtime

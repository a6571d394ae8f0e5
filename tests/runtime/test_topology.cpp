// The topology table (topology.hpp): the docs print it, each kind names its IDL type, and a
// run's counts follow its graph and mode.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {
namespace {

const std::string kSource = COOP_SOURCE_DIR;

// The block of table lines that follows `heading` in a Markdown file.
std::string tableAfter(const std::string& path, const std::string& heading) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line != heading) {
  }
  std::string table;
  while (std::getline(in, line) && (table.empty() || !line.empty())) {
    if (!line.empty() && line[0] == '|') {
      table += line + "\n";
    } else if (!table.empty()) {
      break;
    }
  }
  return table;
}

TEST(Topology, TheDocsTopicTableIsTheTable) {
  EXPECT_EQ(tableAfter(kSource + "/docs/runtime.md", "### Topics (one topic per agent and kind)"),
            topicTableMarkdown())
      << "docs/runtime.md's topic table differs from the topology table: print it with "
         "`coop topics` and paste it in";
}

template <TopicKind K>
void expectItsType() {
  dds::fdds::TypeSupport type(new PubSubOf<K>());
  EXPECT_EQ(type.get_type_name(), std::string("coop::msg::") + ruleOf(K).type);
}

TEST(Topology, EachKindNamesTheIdlTypeItsEndpointsUse) {
  expectItsType<TopicKind::kState>();
  expectItsType<TopicKind::kExternalWrench>();
  expectItsType<TopicKind::kReference>();
  expectItsType<TopicKind::kCommand>();
  expectItsType<TopicKind::kObjectDesired>();
  expectItsType<TopicKind::kObjectState>();
  expectItsType<TopicKind::kPlantStatus>();
  expectItsType<TopicKind::kReady>();
  expectItsType<TopicKind::kRecorderProgress>();
  EXPECT_EQ(topicTable().size(), 9u) << "a kind was added: give it a TopicType and check it here";
}

// decentralized.yaml: a chain, the leader feeds agent 1, agent 2 hears 1, agent 3 hears 2.
TEST(Topology, ReadersFollowTheGraphAndTheOrphansDesiredObjectComesOnlyInRealTime) {
  const Scenario s = loadScenario(kSource + "/scenarios/decentralized.yaml");
  const Topology lockstep(s, Mode::kLockstep, "p");
  const Topology real_time(s, Mode::kRealTime, "p");
  EXPECT_EQ(lockstep.name(TopicKind::kReference, 1), "p/agent_2/reference");
  EXPECT_EQ(lockstep.name(TopicKind::kObjectDesired), "p/object/desired");
  for (std::size_t i = 0; i < s.agentCount(); ++i) {
    const NodeId agent{Role::kAgent, i};
    const CommunicationGraph graph(s.adjacency, s.leader);
    EXPECT_EQ(lockstep.readsAs(agent, TopicKind::kReference, Party::kHearers), graph.neighbours(i));
    EXPECT_EQ(real_time.readsAs(agent, TopicKind::kReference, Party::kHearers), graph.neighbours(i))
        << "an agent reads no reference but its neighbours', in either mode";
    // Agent 1 hears the leader; agents 2 and 3 are off it with a neighbour: they may be
    // orphaned, and only a real-time state gives them the desired object for that.
    EXPECT_EQ(lockstep.stateCarriesDesired(i), i == 0);
    EXPECT_TRUE(real_time.stateCarriesDesired(i));
    EXPECT_TRUE(real_time.readsAs(agent, TopicKind::kObjectDesired, Party::kMayOrphan).empty())
        << "the desired object comes in the state";
    EXPECT_EQ(lockstep.readsAs(agent, TopicKind::kState, Party::kTheAgent),
              std::vector<std::size_t>{i});
    EXPECT_TRUE(lockstep.writes(agent, TopicKind::kCommand, i));
    EXPECT_FALSE(lockstep.writes(agent, TopicKind::kCommand, (i + 1) % s.agentCount()));
  }
  // Each state: its agent; each reference: its hearers; the desired object
  // and the true object: only listeners outside the run; ready: every agent and the recorder.
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kState, 0), 1);      // the recorder has the status
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kReference, 0), 1);  // agent 2
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kReference, 2), 0);  // nobody hears agent 3
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kCommand, 0), 1);    // the recorder has the status
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kObjectDesired), 0);
  EXPECT_EQ(real_time.awaitedReaders(TopicKind::kObjectState), 0);
  EXPECT_EQ(real_time.awaitedWriters(TopicKind::kReady), 4);
  EXPECT_EQ(real_time.readersText(TopicKind::kReference, 0), "agents 2");
  EXPECT_EQ(real_time.readersText(TopicKind::kState, 1), "agent 2");
  EXPECT_EQ(real_time.readersText(TopicKind::kCommand, 1), "the simulator");
  EXPECT_EQ(real_time.writersText(TopicKind::kReady), "agents 1 2 3 and the recorder");
}

TEST(Topology, OnlyTheAwaitedReadersWakeTheirNodeInRealTime) {
  const Scenario s = loadScenario(kSource + "/scenarios/decentralized.yaml");
  const Topology lockstep(s, Mode::kLockstep, "p");
  const Topology real_time(s, Mode::kRealTime, "p");
  const NodeId agent{Role::kAgent, 1};
  const NodeId simulator{Role::kSimulator};
  const NodeId recorder{Role::kRecorder};
  EXPECT_TRUE(real_time.wakes(agent, TopicKind::kState, Party::kTheAgent));
  EXPECT_FALSE(real_time.wakes(agent, TopicKind::kReference, Party::kHearers));
  EXPECT_TRUE(lockstep.wakes(agent, TopicKind::kReference, Party::kHearers));
  EXPECT_TRUE(real_time.wakes(simulator, TopicKind::kCommand, Party::kTheNode));
  EXPECT_FALSE(real_time.wakes(simulator, TopicKind::kRecorderProgress, Party::kTheNode));
  EXPECT_FALSE(lockstep.wakes(recorder, TopicKind::kCommand, Party::kTheNode));
  EXPECT_TRUE(lockstep.wakes(recorder, TopicKind::kPlantStatus, Party::kTheNode));
  EXPECT_TRUE(real_time.wakes(recorder, TopicKind::kPlantStatus, Party::kTheNode));
}

}  // namespace
}  // namespace coop::runtime

// Discovery's wait (endpoints.hpp) counts the endpoints of the run's nodes only: a listener
// outside the run on an awaited topic (a monitor, another vendor's reader, a test's probe)
// fills no node's count, so a node does not start before the peer the topology means has
// matched it. Over each transport's lockstep set, where a sample written before that match is
// lost for good.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "../middleware/loopback_support.hpp"
#include "coop/core/scenario/scenario.hpp"
#include "coop/middleware/participant.hpp"
#include "coop/middleware/profiles.hpp"
#include "coop/runtime/endpoints.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {
namespace {

using RefPubSub = PubSubOf<TopicKind::kReference>;

class DiscoveryWait : public ::testing::TestWithParam<const char*> {
 protected:
  DiscoveryWait()
      : scenario_(loadScenario(std::string(COOP_SOURCE_DIR) + "/scenarios/decentralized.yaml")),
        options_(makeOptions(GetParam())),
        topology_(scenario_, options_.mode, options_.topic_prefix) {}

  static Options makeOptions(const char* set) {
    Options o;
    o.profiles = {std::string(COOP_SOURCE_DIR) + "/profiles/coop.xml", set};
    dds::loadProfileSet(o.profiles);
    o.domain = dds::test::testDomain();
    o.topic_prefix = dds::test::testTopic();
    return o;
  }
  std::string referenceTopic() const { return topology_.name(TopicKind::kReference, 0); }
  /// The agents that hear agent 1 (its reference's awaited readers).
  std::vector<std::size_t> hearersOfAgent1() const {
    std::vector<std::size_t> hearers;
    for (std::size_t j = 0; j < scenario_.agentCount(); ++j) {
      const auto heard =
          topology_.readsAs({Role::kAgent, j}, TopicKind::kReference, Party::kHearers);
      if (std::find(heard.begin(), heard.end(), 0u) != heard.end()) {
        hearers.push_back(j);
      }
    }
    return hearers;
  }
  std::unique_ptr<dds::Participant> node(const std::string& identity) const {
    return std::make_unique<dds::Participant>(options_.domain,
                                              nodeProfiles(scenario_, options_, identity));
  }
  std::unique_ptr<dds::Participant> outsider() const {
    return std::make_unique<dds::Participant>(options_.domain, options_.profiles);
  }

  Scenario scenario_;
  Options options_;
  Topology topology_;
};

TEST_P(DiscoveryWait, AWriterWaitsForItsNodesReadersNotForAListenerOutsideTheRun) {
  const std::vector<std::size_t> hearers = hearersOfAgent1();
  ASSERT_FALSE(hearers.empty()) << "the decentralized graph gives agent 1 no hearer";
  auto agent_1 = node("agent_1");
  NodeEndpoints endpoints(*agent_1, topology_, {Role::kAgent, 0});
  auto reference = endpoints.writer<TopicKind::kReference>(0);

  // As many outside readers as the writer awaits: a bare count would be full.
  auto listener = outsider();
  std::vector<dds::Reader<RefPubSub>> outside;
  for (std::size_t r = 0; r < hearers.size(); ++r) {
    outside.push_back(listener->reader<RefPubSub>(referenceTopic()));
  }
  ASSERT_TRUE(dds::test::waitUntil(
      [&] { return reference.matched() >= static_cast<int>(hearers.size()); }, 20));
  EXPECT_FALSE(endpoints.matchedEverything());
  EXPECT_NE(endpoints.unmatched().find("outside the run"), std::string::npos)
      << endpoints.unmatched();

  std::vector<std::unique_ptr<dds::Participant>> nodes;
  std::vector<dds::Reader<RefPubSub>> inside;
  for (std::size_t j : hearers) {
    nodes.push_back(node("agent_" + std::to_string(j + 1)));
    inside.push_back(nodes.back()->reader<RefPubSub>(referenceTopic()));
  }
  EXPECT_TRUE(dds::test::waitUntil([&] { return endpoints.matchedEverything(); }, 20))
      << endpoints.unmatched();
}

TEST_P(DiscoveryWait, AReaderWaitsForItsNodesWriterNotForAWriterOutsideTheRun) {
  const std::vector<std::size_t> hearers = hearersOfAgent1();
  ASSERT_FALSE(hearers.empty());
  const NodeId hearer{Role::kAgent, hearers.front()};
  auto agent = node("agent_" + std::to_string(hearer.agent + 1));
  NodeEndpoints endpoints(*agent, topology_, hearer);
  auto heard = endpoints.readers<TopicKind::kReference>(Party::kHearers);
  const std::vector<std::size_t> heard_agents =
      topology_.readsAs(hearer, TopicKind::kReference, Party::kHearers);
  ASSERT_FALSE(heard.empty());

  // A writer outside the run on every reference topic the hearer reads.
  auto rogue = outsider();
  std::vector<dds::Writer<RefPubSub>> outside;
  for (std::size_t i : heard_agents) {
    outside.push_back(rogue->writer<RefPubSub>(topology_.name(TopicKind::kReference, i)));
  }
  const auto every_reader_matched = [&] {
    return std::all_of(heard.begin(), heard.end(),
                       [](const dds::Reader<RefPubSub>& r) { return r.matched() >= 1; });
  };
  ASSERT_TRUE(dds::test::waitUntil(every_reader_matched, 20));
  EXPECT_FALSE(endpoints.matchedEverything());

  std::vector<std::unique_ptr<dds::Participant>> nodes;
  std::vector<dds::Writer<RefPubSub>> inside;
  for (std::size_t i : heard_agents) {
    nodes.push_back(node("agent_" + std::to_string(i + 1)));
    inside.push_back(nodes.back()->writer<RefPubSub>(topology_.name(TopicKind::kReference, i)));
  }
  EXPECT_TRUE(dds::test::waitUntil([&] { return endpoints.matchedEverything(); }, 20))
      << endpoints.unmatched();
}

INSTANTIATE_TEST_SUITE_P(Transports, DiscoveryWait, ::testing::Values("reliable", "udp_reliable"),
                         [](const auto& param_info) { return std::string(param_info.param); });

}  // namespace
}  // namespace coop::runtime

#pragma once
// A node's endpoints, made as the topology says (topology.hpp): each reader and writer is
// created for the node's role and index, with the matches discovery waits for and the words
// that name them when they do not come. A node asking for an endpoint the table does not give
// its role is a programming error (std::logic_error).

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "coop/middleware/participant.hpp"
#include "coop/runtime/handshake.hpp"
#include "coop/runtime/topology.hpp"

namespace coop::runtime {

class NodeEndpoints {
 public:
  NodeEndpoints(dds::Participant& participant, const Topology& topology, NodeId me)
      : participant_(participant), topology_(topology), me_(me) {}

  /// One reader per topic `me` reads as `party`, in increasing agent order.
  template <TopicKind K>
  std::vector<dds::Reader<PubSubOf<K>>> readers(Party party) {
    std::vector<dds::Reader<PubSubOf<K>>> made;
    for (std::size_t agent : topology_.readsAs(me_, K, party)) {
      made.push_back(make<K>(party, agent));
    }
    return made;
  }
  /// The one reader `me` has of `kind` as `party`; throws std::logic_error if the table gives
  /// it none or several.
  template <TopicKind K>
  dds::Reader<PubSubOf<K>> reader(Party party) {
    const std::vector<std::size_t> topics = topology_.readsAs(me_, K, party);
    if (topics.size() != 1) {
      throw std::logic_error(topology_.topicText(K) + ": the topology gives this node " +
                             std::to_string(topics.size()) + " readers, not one");
    }
    return make<K>(party, topics[0]);
  }
  /// The writer of `kind` for topic agent `agent`; std::logic_error if `me` does not write it.
  template <TopicKind K>
  dds::Writer<PubSubOf<K>> writer(std::size_t agent = 0) {
    if (!topology_.writes(me_, K, agent)) {
      throw std::logic_error(topology_.topicText(K, agent) + ": not written by this node");
    }
    dds::Writer<PubSubOf<K>> w = participant_.writer<PubSubOf<K>>(topology_.name(K, agent));
    const int needed = topology_.awaitedReaders(K, agent);
    if (needed > 0) {
      checks_.push_back({[p = &participant_, w] { return p->matchedRunNodes(w); },
                         [w] { return w.matched(); }, needed,
                         "readers of " + topology_.topicText(K, agent) + " (" +
                             topology_.readersText(K, agent) + ")",
                         topology_.name(K, agent), false});
    }
    return w;
  }

  /// Every awaited endpoint has its matches.
  bool matchedEverything() const {
    for (const Check& c : checks_) {
      if (c.matched() < c.needed) {
        return false;
      }
    }
    return true;
  }
  /// What discovery has not matched yet, for the error after the discovery timeout.
  std::string unmatched() const {
    UnmatchedReport report(participant_);
    for (const Check& c : checks_) {
      const int of_nodes = c.matched();
      report.add(c.what, of_nodes, c.needed,
                 c.is_reader ? participant_.discoveredWriters(c.topic)
                             : participant_.discoveredReaders(c.topic),
                 c.matched_any() - of_nodes);
    }
    return report.text();
  }

 private:
  struct Check {
    std::function<int()> matched;      // endpoints of the run's nodes
    std::function<int()> matched_any;  // and listeners outside the run
    int needed;
    std::string what;
    std::string topic;
    bool is_reader;
  };

  template <TopicKind K>
  dds::Reader<PubSubOf<K>> make(Party party, std::size_t agent) {
    dds::Reader<PubSubOf<K>> r =
        participant_.reader<PubSubOf<K>>(topology_.name(K, agent), topology_.wakes(me_, K, party));
    if (topology_.awaits(me_, K, party)) {
      checks_.push_back({[p = &participant_, r] { return p->matchedRunNodes(r); },
                         [r] { return r.matched(); }, topology_.awaitedWriters(K, agent),
                         topology_.topicText(K, agent) + " from " + topology_.writersText(K, agent),
                         topology_.name(K, agent), true});
    }
    return r;
  }

  dds::Participant& participant_;
  const Topology& topology_;
  NodeId me_;
  std::vector<Check> checks_;
};

}  // namespace coop::runtime

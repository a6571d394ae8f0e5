#pragma once
// What a surviving agent listens to once another agent is lost (docs/faults_model.md, "The
// links"). Agent i's admittance (Eq. 6) and load feed-forward (Eq. 8) average its inputs, the
// leader with weight b_i and each neighbour j with a_ij. A lost neighbour's input is dropped
// while the agent has another one; an agent left with no input at all (an orphan: every agent it
// heard is lost) takes the leader in their place where it can hear the leader, and otherwise
// keeps the last estimate it received, held still. Either way the normaliser Nbar_i is kept.

#include <cstddef>
#include <vector>

namespace coop {

struct AgentLossRule {
  /// An orphan hears the leader (the desired object) in place of the lost neighbours, with
  /// their summed weight. Off: it keeps their last estimates for the rest of the run.
  bool orphan_hears_leader = true;
};

/// One input of agent i: the leader (b_i) or a neighbour (a_ij).
struct InputLink {
  double nominal_weight = 0.0;  // b_i or a_ij of the graph
  bool lost = false;            // the agent at the other end was detected lost (not the leader)
  double weight = 0.0;          // the weight the agent uses, after the rule
  bool last_estimate = false;   // a lost neighbour whose last sample, held still, is kept
};

/// An input at its nominal weight, as the graph gives it.
inline InputLink nominalLink(double weight) noexcept {
  InputLink link;
  link.nominal_weight = weight;
  link.weight = weight;
  return link;
}

/// Sets `weight` and `last_estimate` of the leader link and of every neighbour link from their
/// nominal weights and `lost` flags. Allocates nothing.
inline void applyAgentLossRule(const AgentLossRule& rule, InputLink& leader,
                               std::vector<InputLink>& neighbours) noexcept {
  bool has_live_input = leader.nominal_weight > 0.0;
  double lost_weight = 0.0;
  for (const InputLink& n : neighbours) {
    has_live_input = has_live_input || !n.lost;
    lost_weight += n.lost ? n.nominal_weight : 0.0;
  }
  leader.weight = leader.nominal_weight;
  for (InputLink& n : neighbours) {
    n.last_estimate = false;
    n.weight = n.lost ? 0.0 : n.nominal_weight;
  }
  if (has_live_input || neighbours.empty()) {
    return;
  }
  if (rule.orphan_hears_leader) {
    leader.weight = lost_weight;
    return;
  }
  for (InputLink& n : neighbours) {
    n.weight = n.nominal_weight;
    n.last_estimate = true;
  }
}

}  // namespace coop

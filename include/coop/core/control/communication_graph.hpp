#pragma once
// The communication graph of section II.A: a_ij = weight with which agent i hears agent j,
// b_i = weight with which agent i hears the leader (the desired object state).

#include <cstddef>
#include <string>
#include <vector>

namespace coop {

class CommunicationGraph {
 public:
  /// Throws std::invalid_argument naming the offending entry when the matrices are not square
  /// and consistent, a weight is negative or non-finite, an agent hears itself, or an agent is
  /// not reached from the leader through directed edges.
  CommunicationGraph(std::vector<std::vector<double>> adjacency, std::vector<double> leader);

  std::size_t agentCount() const noexcept { return leader_.size(); }
  double adjacency(std::size_t i, std::size_t j) const noexcept { return adjacency_[i][j]; }
  double leader(std::size_t i) const noexcept { return leader_[i]; }
  /// The agents j with a_ij > 0, in increasing order.
  const std::vector<std::size_t>& neighbours(std::size_t i) const noexcept {
    return neighbours_[i];
  }
  /// Nbar_i = sum_j a_ij + b_i (Eq. 6).
  double normaliser(std::size_t i) const noexcept;
  /// True when no agent hears another (every agent hears only the leader).
  bool isCentralized() const noexcept;

 private:
  std::vector<std::vector<double>> adjacency_;
  std::vector<double> leader_;
  std::vector<std::vector<std::size_t>> neighbours_;
};

}  // namespace coop

#include "coop/core/control/communication_graph.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace coop {
namespace {

[[noreturn]] void fail(const std::string& message) {
  throw std::invalid_argument(message);
}

}  // namespace

CommunicationGraph::CommunicationGraph(std::vector<std::vector<double>> adjacency,
                                       std::vector<double> leader)
    : adjacency_(std::move(adjacency)), leader_(std::move(leader)) {
  const std::size_t n = leader_.size();
  if (n == 0) {
    fail("leader: the graph has no agents");
  }
  if (adjacency_.size() != n) {
    std::ostringstream m;
    m << "adjacency: has " << adjacency_.size() << " rows but leader has " << n << " entries";
    fail(m.str());
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(leader_[i]) || leader_[i] < 0.0) {
      std::ostringstream m;
      m << "leader[" << i << "]: " << leader_[i] << " is not a finite non-negative weight";
      fail(m.str());
    }
    if (adjacency_[i].size() != n) {
      std::ostringstream m;
      m << "adjacency[" << i << "]: has " << adjacency_[i].size() << " entries, expected " << n;
      fail(m.str());
    }
    for (std::size_t j = 0; j < n; ++j) {
      const double a = adjacency_[i][j];
      if (!std::isfinite(a) || a < 0.0) {
        std::ostringstream m;
        m << "adjacency[" << i << "][" << j << "]: " << a << " is not a finite non-negative weight";
        fail(m.str());
      }
      if (i == j && a != 0.0) {
        std::ostringstream m;
        m << "adjacency[" << i << "][" << i << "]: " << a << ", an agent cannot hear itself";
        fail(m.str());
      }
    }
  }
  neighbours_.assign(n, {});
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (adjacency_[i][j] > 0.0) {
        neighbours_[i].push_back(j);
      }
    }
  }
  // Information flows from the leader to i when b_i > 0, and from j to i when a_ij > 0.
  std::vector<bool> reached(n, false);
  std::vector<std::size_t> frontier;
  for (std::size_t i = 0; i < n; ++i) {
    if (leader_[i] > 0.0) {
      reached[i] = true;
      frontier.push_back(i);
    }
  }
  while (!frontier.empty()) {
    const std::size_t j = frontier.back();
    frontier.pop_back();
    for (std::size_t i = 0; i < n; ++i) {
      if (!reached[i] && adjacency_[i][j] > 0.0) {
        reached[i] = true;
        frontier.push_back(i);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!reached[i]) {
      std::ostringstream m;
      m << "agent " << i
        << " is not reached from the leader (no path of b and a edges leads to it)";
      fail(m.str());
    }
  }
}

double CommunicationGraph::normaliser(std::size_t i) const noexcept {
  double sum = leader_[i];
  for (std::size_t j : neighbours_[i]) {
    sum += adjacency_[i][j];
  }
  return sum;
}

bool CommunicationGraph::isCentralized() const noexcept {
  for (const auto& n : neighbours_) {
    if (!n.empty()) {
      return false;
    }
  }
  return true;
}

}  // namespace coop

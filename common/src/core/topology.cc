#include "skein/core/topology.h"

#include <algorithm>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

namespace skein::core {

Topology::Topology(int num_agents, std::vector<Edge> edges)
    : num_agents_(num_agents), edges_(std::move(edges)) {
  if (num_agents_ < 1) throw std::invalid_argument("Topology: need at least one agent");
  std::set<std::pair<int, int>> seen;
  std::vector<std::vector<std::pair<int, int>>> lists(num_agents_);
  for (int e = 0; e < num_edges(); ++e) {
    const Edge& ed = edges_[e];
    if (ed.i < 0 || ed.j < 0 || ed.i >= num_agents_ || ed.j >= num_agents_) {
      throw std::invalid_argument("Topology: edge " + std::to_string(e) +
                                  " names an agent outside [0, " + std::to_string(num_agents_) +
                                  ")");
    }
    if (ed.i == ed.j)
      throw std::invalid_argument("Topology: self-loop at edge " + std::to_string(e));
    if (!seen.insert({std::min(ed.i, ed.j), std::max(ed.i, ed.j)}).second) {
      throw std::invalid_argument("Topology: duplicate edge " + std::to_string(e));
    }
    lists[ed.i].push_back({ed.j, e});
    lists[ed.j].push_back({ed.i, e});
  }
  offset_.assign(num_agents_ + 1, 0);
  for (int i = 0; i < num_agents_; ++i) {
    std::sort(lists[i].begin(), lists[i].end());
    offset_[i + 1] = offset_[i] + static_cast<int>(lists[i].size());
    for (const auto& [j, e] : lists[i]) {
      adj_.push_back(j);
      adj_edge_.push_back(e);
    }
  }
}

int Topology::max_degree() const {
  int m = 0;
  for (int i = 0; i < num_agents_; ++i) m = std::max(m, degree(i));
  return m;
}

Eigen::MatrixXd Topology::CalcAdjacency(const std::vector<std::uint8_t>& alive) const {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(num_agents_, num_agents_);
  for (int e = 0; e < num_edges(); ++e) {
    if (!alive.empty() && !alive[e]) continue;
    w(edges_[e].i, edges_[e].j) = 1.0;
    w(edges_[e].j, edges_[e].i) = 1.0;
  }
  return w;
}

Eigen::MatrixXd Topology::CalcLaplacian(const std::vector<std::uint8_t>& alive) const {
  const Eigen::MatrixXd w = CalcAdjacency(alive);
  Eigen::MatrixXd l = -w;
  l.diagonal() = w.rowwise().sum();
  return l;
}

Eigen::VectorXd Topology::CalcShiftedLaplacianEigenvalues(
    const std::vector<std::uint8_t>& alive) const {
  Eigen::MatrixXd m = CalcLaplacian(alive);
  m.diagonal().array() += 1.0;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m, Eigen::EigenvaluesOnly);
  return solver.eigenvalues();
}

double Topology::CalcLemma1Bound() const {
  double bound = 0.0;
  for (int i = 0; i < num_agents_; ++i) {
    const int d = degree(i);
    if (d == 0) continue;
    double sum = 0.0;
    for (const int* j = neighbours_begin(i); j != neighbours_end(i); ++j) sum += degree(*j);
    bound = std::max(bound, d + sum / d);
  }
  return bound;
}

}  // namespace skein::core

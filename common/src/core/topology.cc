#include "skein/core/topology.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace skein::core {

Topology::Topology(int num_agents, std::vector<Edge> edges)
    : num_agents_(num_agents), edges_(std::move(edges)) {
  if (num_agents_ < 1) throw std::invalid_argument("Topology: need at least one agent");
  // The first edge (in order) that is out of range or a self-loop; the edges before it are valid.
  int first_bad = num_edges();
  for (int e = 0; e < num_edges() && first_bad == num_edges(); ++e) {
    const Edge& ed = edges_[e];
    if (ed.i < 0 || ed.j < 0 || ed.i >= num_agents_ || ed.j >= num_agents_ || ed.i == ed.j) {
      first_bad = e;
    }
  }
  // CSR by counting (O(N + E)), then each list sorted by (neighbour, edge id).
  offset_.assign(num_agents_ + 1, 0);
  for (int e = 0; e < first_bad; ++e) {
    ++offset_[edges_[e].i + 1];
    ++offset_[edges_[e].j + 1];
  }
  for (int i = 0; i < num_agents_; ++i) offset_[i + 1] += offset_[i];
  std::vector<std::pair<int, int>> entries(offset_[num_agents_]);
  std::vector<int> fill(offset_.begin(), offset_.end() - 1);
  for (int e = 0; e < first_bad; ++e) {
    entries[fill[edges_[e].i]++] = {edges_[e].j, e};
    entries[fill[edges_[e].j]++] = {edges_[e].i, e};
  }
  // A duplicate shows as two equal neighbours in one sorted list; the loop above threw at the
  // later of the two, so report the smallest such later index (it precedes first_bad).
  int first_duplicate = num_edges();
  for (int i = 0; i < num_agents_; ++i) {
    const auto begin = entries.begin() + offset_[i], end = entries.begin() + offset_[i + 1];
    std::sort(begin, end);
    for (auto it = begin; it != end && it + 1 != end; ++it) {
      if (it->first == (it + 1)->first)
        first_duplicate = std::min(first_duplicate, (it + 1)->second);
    }
  }
  if (first_duplicate < num_edges()) {
    throw std::invalid_argument("Topology: duplicate edge " + std::to_string(first_duplicate));
  }
  if (first_bad < num_edges()) {
    const Edge& ed = edges_[first_bad];
    if (ed.i == ed.j && ed.i >= 0 && ed.i < num_agents_) {
      throw std::invalid_argument("Topology: self-loop at edge " + std::to_string(first_bad));
    }
    throw std::invalid_argument("Topology: edge " + std::to_string(first_bad) +
                                " names an agent outside [0, " + std::to_string(num_agents_) + ")");
  }
  adj_.resize(entries.size());
  adj_edge_.resize(entries.size());
  for (std::size_t k = 0; k < entries.size(); ++k) {
    adj_[k] = entries[k].first;
    adj_edge_[k] = entries[k].second;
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

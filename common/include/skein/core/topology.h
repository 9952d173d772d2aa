#pragma once
/// @file
/// The base communication graph: adjacency, degrees, the Laplacian L = D - W, the Lemma 1 bound on
/// lambda_max(L), and the eigenvalues of I + L that drive every error mode (paper Section II,
/// III-A).

#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "skein/core/swarm_spec.h"

namespace skein::core {

/// An undirected graph on N agents stored as sorted adjacency lists (CSR), with a stable edge id
/// per undirected link (the index in the edge list it was built from) and per directed channel.
class Topology {
 public:
  /// @throws std::invalid_argument on self-loops, duplicate edges or indices outside [0, N).
  Topology(int num_agents, std::vector<Edge> edges);

  int num_agents() const { return num_agents_; }
  const std::vector<Edge>& edges() const { return edges_; }
  int num_edges() const { return static_cast<int>(edges_.size()); }

  /// Neighbours of agent i, ascending; the k-th neighbour uses undirected edge
  /// neighbour_edge(i)[k].
  const int* neighbours_begin(int i) const { return adj_.data() + offset_[i]; }
  const int* neighbours_end(int i) const { return adj_.data() + offset_[i + 1]; }
  const int* neighbour_edges_begin(int i) const { return adj_edge_.data() + offset_[i]; }
  int degree(int i) const { return offset_[i + 1] - offset_[i]; }
  /// Index of agent i's first entry in the adjacency arrays (neighbours_begin(i) - adjacency
  /// start).
  int adjacency_offset(int i) const { return offset_[i]; }
  /// adjacency_offset(i) for i in [0, N], as one array.
  const int* adjacency_offsets() const { return offset_.data(); }
  int max_degree() const;

  /// Id of the directed channel from -> to over undirected edge e: 2e + (from < to ? 0 : 1).
  static int ChannelId(int edge, int from, int to) { return 2 * edge + (from < to ? 0 : 1); }

  /// Adjacency W restricted to the links whose `alive[e]` is true (all links if empty).
  Eigen::MatrixXd CalcAdjacency(const std::vector<std::uint8_t>& alive = {}) const;
  /// Laplacian L = D - W of the alive subgraph.
  Eigen::MatrixXd CalcLaplacian(const std::vector<std::uint8_t>& alive = {}) const;
  /// Eigenvalues of I + L, ascending (all >= 1 for an undirected graph).
  Eigen::VectorXd CalcShiftedLaplacianEigenvalues(
      const std::vector<std::uint8_t>& alive = {}) const;
  /// Lemma 1 (Anderson–Morley): lambda_max(L) <= max over i with d_i > 0 of d_i + m_i, where m_i is
  /// the mean degree of i's neighbours. 0 for a graph without edges.
  double CalcLemma1Bound() const;

 private:
  int num_agents_;
  std::vector<Edge> edges_;
  std::vector<int> offset_;
  std::vector<int> adj_;
  std::vector<int> adj_edge_;
};

}  // namespace skein::core

#include "skein/core/error_system.h"

namespace skein::core {

Eigen::MatrixXd CalcErrorSystemMatrix(const Topology& topology, const Gains& gains, double sigma_s,
                                      int tau_m, const NetworkRealization& r) {
  const int n = topology.num_agents();
  const int block = 2 * n;
  const int dim = block * (tau_m + 1);
  Eigen::MatrixXd phi = Eigen::MatrixXd::Zero(dim, dim);
  // sigma * B * K = [[0, 0], [sigma k1, sigma k2]]: only the velocity row is non-zero.
  const double gk1 = sigma_s * gains.k1;
  const double gk2 = sigma_s * gains.k2;
  for (int i = 0; i < n; ++i) {
    const int row = 2 * i;
    phi(row, row) += 1.0;
    phi(row, row + 1) += sigma_s;
    phi(row + 1, row + 1) += 1.0;
    int alive_degree = 0;
    const int* nb = topology.neighbours_begin(i);
    const int* ne = topology.neighbour_edges_begin(i);
    for (int k = 0; k < topology.degree(i); ++k) {
      const int j = nb[k];
      const int e = ne[k];
      if (!r.link_alive[e]) continue;
      ++alive_degree;
      const int l = r.channel_delay[Topology::ChannelId(e, j, i)];
      const int col = block * l + 2 * j;
      phi(row + 1, col) += gk1;
      phi(row + 1, col + 1) += gk2;
    }
    const int l = r.internal_delay[i];
    const int col = block * l + 2 * i;
    phi(row + 1, col) -= (1.0 + alive_degree) * gk1;
    phi(row + 1, col + 1) -= (1.0 + alive_degree) * gk2;
  }
  for (int l = 0; l < tau_m; ++l) {
    phi.block(Eigen::Index{block} * (l + 1), Eigen::Index{block} * l, block, block).setIdentity();
  }
  return phi;
}

Eigen::Matrix2d CalcModeMatrix(const Gains& gains, double sigma_s, double lambda) {
  Eigen::Matrix2d m;
  m << 1.0, sigma_s, -sigma_s * lambda * gains.k1, 1.0 - sigma_s * lambda * gains.k2;
  return m;
}

}  // namespace skein::core

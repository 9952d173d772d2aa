#pragma once
/// @file
/// The error system of one axis under delays (paper Eq. 14, 18, 19): the companion matrix Phi(t)
/// over the stacked error [delta(t); delta(t-1); ...; delta(t-tau_m)], delta_i = [dx_i, dv_i].

#include <Eigen/Dense>

#include "skein/core/network_process.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// Builds Phi(t) for one axis (dimension 2N(tau_m+1)). Block row 0 is
/// @f[ \delta_i(t+1) = \tilde A \delta_i(t) - \sigma B K [(1+d_i(t))\,\delta_i(t-\tau_{ii})
///      - \sum_j w_{ij}(t)\,\delta_j(t-\tau_{ji})] @f]
/// with A~ = [[1, sigma], [0, 1]], B = [0; 1], K = [k1, k2], d_i(t) the number of alive links of i.
/// The degree term d_i goes with the internal delay tau_ii (NOTES.md reading of Eq. 12/13); the
/// other block rows shift the history down (identity blocks on the sub-diagonal).
/// State ordering: index 2N*l + 2i + {0: position, 1: velocity} holds delta_i(t-l).
/// @pre every delay in `r` is in [0, tau_m].
Eigen::MatrixXd CalcErrorSystemMatrix(const Topology& topology, const Gains& gains, double sigma_s,
                                      int tau_m, const NetworkRealization& r);

/// The delay-free one-axis mode matrix M(lambda) = [[1, sigma], [-sigma lambda k1,
/// 1 - sigma lambda k2]] of paper Eq. 9, lambda an eigenvalue of I + L.
Eigen::Matrix2d CalcModeMatrix(const Gains& gains, double sigma_s, double lambda);

}  // namespace skein::core

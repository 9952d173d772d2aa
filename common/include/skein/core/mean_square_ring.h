#pragma once
/// @file
/// The mean-square radius rho(T) (Eq. 19) on a ring with i.i.d. Bernoulli links and equal delay
/// laws, from its Fourier structure: O(N tau_m^3) per bisection step instead of a dense solve.

#include "skein/core/delay_model.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// True if `topology` is the cycle 0-1-...-(N-1)-0 with N >= 3 (edges in any order and
/// orientation), every internal delay law equal and every channel delay law equal: then the
/// dihedral group acts on T and the construction below applies.
bool IsSymmetricRing(const Topology& topology, const DelayModel& delays);

/// rho(T) on a symmetric ring, bracketed: lower <= rho(T) <= upper.
///
/// Derivation. On the reduced state (L = tau_m + 2 lags per agent), write Psi = E[Psi] + Delta.
/// T(Q) = D(Q) + N(Q) with D(Q) = E[Psi] Q E[Psi]^T and N(Q) = E[Delta Q Delta^T]; both map PSD
/// matrices to PSD matrices, so the Perron eigenvector of T may be averaged over the dihedral group
/// (as in CalcInvariantOperatorMatrix): rho(T) is attained on block-circulant, reflection-even Q,
/// Q_(m,i),(m',k) = f_mm'(k - i), with symbol Qhat(phi) = sum_d f(d) e^{i phi d} (real symmetric,
/// even in phi) at phi_s = 2 pi s / N. There
///  - D acts per mode: Qhat(phi) -> A(phi) Qhat A(phi)^T, A(phi) the L x L companion of
///    x(t+2) = 2x(t+1) - x(t) + sum_l chat_l (a_lead x(t+1-l) + a_lag x(t-l)),
///    chat_l = -(1 + 2p) P_int(l) + 2p cos(phi) P_ch(l), a_lead = sigma k2,
///    a_lag = sigma (sigma k1 - k2); so rho(D) = max_phi rho(A(phi))^2.
///  - Delta lives in the rows x_i(t+2) and its entries are correlated only between rows that share
///    a link (|i - k| <= 1), so N(Q) = (alpha_0 + 2 alpha_1 cos phi) E_00 in symbol form: rank 2,
///    with alpha_d(Q) = N(Q)_(0,i),(0,i+d) = (1/N) sum_s <W_d(phi_s), Qhat(phi_s)> (W_d from the
///    link and delay covariances, see the .cc).
/// For cone-preserving D, N and lambda > rho(D): rho(D + N) < lambda iff
/// rho(N (lambda - D)^-1) < 1, and rho(N (lambda - D)^-1) decreases in lambda. Its non-zero
/// spectrum is that of the 2 x 2 matrix K(lambda)_dr = (1/N) sum_s c_r(phi_s)
/// <W_d(phi_s), X_s(lambda)> (c_0 = 1, c_1 = 2 cos phi) where X_s solves the Stein equation
/// lambda X - A X A^T = E_00 (complex Schur form of A(phi_s), once per mode). rho(T) is the
/// lambda > rho(D) with rho(K(lambda)) = 1 (or rho(D) if there is none): found by bisection.
struct RingMeanSquareRadius {
  double lower = 0.0;
  double upper = 0.0;
  double mean_radius = 0.0;  ///< rho(D) = max over modes of rho(A(phi))^2
  int bisections = 0;
  int modes = 0;  ///< Fourier modes evaluated (s = 0..N/2)
};

/// @param rel_tol stop when upper - lower <= rel_tol * upper.
/// @pre IsSymmetricRing(topology, delays); p the survival probability of every link.
RingMeanSquareRadius CalcRingMeanSquareRadius(const Topology& topology, const Gains& gains,
                                              double sigma_s, const DelayModel& delays, double p,
                                              double rel_tol = 1e-12);

}  // namespace skein::core

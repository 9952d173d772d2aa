#pragma once
/// @file
/// rho(Phi) of a constant delay assignment on a ring (Eq. 12-14) without eigenvalues: zeros of the
/// N x N characteristic matrix M(z) counted by the argument principle, the largest found by secant.

#include <complex>
#include <cstdint>
#include <vector>

#include "skein/core/delay_margin.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// The largest modulus of a zero of det M(z) (= rho of the reduced companion), bracketed.
struct RingDelayRadius {
  double rho = 0.0;    ///< modulus of a zero found (the lower end of the bracket)
  double upper = 0.0;  ///< the sampled winding count says no zero has modulus >= upper
  /// upper - rho <= rel_tol * upper. False if a count was unreliable (see CountOutside).
  bool converged = false;
  int circles = 0;               ///< winding counts taken
  std::int64_t evaluations = 0;  ///< determinant evaluations (each O(N))
};

/// For a ring (one cycle, N >= 3) with every link alive: M(z) = (z-1)^2 I + q(z) B(z),
/// q(z) = sigma (sigma k1 - k2 + k2 z), B_ii = 3 z^-tau_ii, B_ij = -z^-tau_ji (the factor of
/// CalcConstantDelayCharPoly). It is cyclic tridiagonal, so det M(z) costs O(N): a tridiagonal LU
/// with partial pivoting of the ring cut open at one agent, and the Schur complement of that agent.
/// The compact characteristic polynomial z^S det M(z) (S = sum of the lags read) is monic of
/// degree S + 2N, so the number of companion eigenvalues with |z| > r is 2N - wind_r(det M).
/// The winding number is sampled on the upper half circle (the coefficients are real), from
/// max(256, 2 (2N + S)) intervals, each bisected while its argument change, the change the
/// end slopes predict, or ln|det| moves by too much; it is not a proof (zeros very close to the
/// circle and to each other could hide in one interval), so a radius counts as converged only if
/// a zero verified by secant lies within the tolerance of the counted upper end.
class RingDelayRadiusSolver {
 public:
  RingDelayRadiusSolver(const Topology& topology, const Gains& gains, double sigma_s);

  /// True if the topology is a single cycle with N >= 3 (otherwise nothing else may be called).
  bool ok() const { return ok_; }

  /// The number of eigenvalues of the reduced companion with |z| > r, or -1 if the sampled
  /// winding number was not close to an integer or a bisection reached rounding level.
  int CountOutside(const ConstantDelays& delays, double r) const;

  /// rho to relative tolerance rel_tol: winding counts bisect [0, row-sum bound]; once at most
  /// one conjugate pair lies outside the circle, a secant iteration on det M from the sharpest
  /// argument drop finds it (its modulus becomes the lower end).
  RingDelayRadius Radius(const ConstantDelays& delays, double rel_tol = 1e-9) const;

  /// det M(z) (for tests; it may overflow where the internal log-scaled form does not).
  std::complex<double> Determinant(const ConstantDelays& delays, std::complex<double> z) const;

 private:
  struct Prepared;
  struct Count {
    int outside = -1;
    double theta_drop = 0.0;  // where the argument falls fastest (a zero just outside)
    std::int64_t evaluations = 0;
  };
  void Prepare(const ConstantDelays& delays, Prepared* p) const;
  Count CountOn(const Prepared& p, double r) const;

  bool ok_ = false;
  int n_ = 0;
  double c0_ = 0.0, c1_ = 0.0;  // q(z) = c0 + c1 z
  std::vector<int> cycle_;      // agents in cycle order
  std::vector<int> ch_prev_;    // channel cycle[k-1] -> cycle[k]
  std::vector<int> ch_next_;    // channel cycle[k+1] -> cycle[k]
};

}  // namespace skein::core

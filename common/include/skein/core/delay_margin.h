#pragma once
/// @file
/// Worst-case constant delays (Section III-B, Eq. 12-14, every link alive): rho(Phi) per assignment
/// and the largest delay bound with every assignment stable (internal, channel, both).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// A constant delay assignment, in steps, with every base link alive.
struct ConstantDelays {
  std::vector<int> internal;  ///< tau_ii per agent (size N)
  std::vector<int> channel;   ///< tau_ji per directed channel, by Topology::ChannelId (size 2|E|)
  int MaxDelay() const;
  /// All-zero delays for `topology`.
  static ConstantDelays Zero(const Topology& topology);
};

/// The reduced companion matrix of the constant-delay error system, dimension N(L+2) with
/// L = d.MaxDelay(). Eliminating the velocity, v_i(t) = (x_i(t+1) - x_i(t)) / sigma, Eq. 12 becomes
/// @f[ x_i(t+2) = 2x_i(t+1) - x_i(t) + \sigma\sum_a c_a\,[(\sigma k_1 - k_2)\,x_j(t-l)
///      + k_2\,x_j(t-l+1)] @f]
/// over the atoms a = (i, j, l): c = -(1 + d_i) at (i, i, tau_ii) and c = 1 at (i, j, tau_ji) for
/// every neighbour j. The state is [x(t+1); x(t); ...; x(t-L)]. Its spectrum is the non-zero
/// spectrum of Phi (Eq. 14 with tau_m = L): Phi leaves the "consistent" subspace
/// v(t-l) = (x(t-l+1) - x(t-l)) / sigma invariant and acts on the quotient as a nilpotent shift.
Eigen::MatrixXd CalcReducedCompanionMatrix(const Topology& topology, const Gains& gains,
                                           double sigma_s, const ConstantDelays& delays);

/// The coefficients (ascending, monic, degree N(L+2)) of
/// @f[ p(z) = z^{NL}\det\big[(z-1)^2 I + \sigma\,(\sigma k_1 - k_2 + k_2 z)\,B(z)\big],\quad
///     B_{ii} = (1 + d_i) z^{-\tau_{ii}},\ B_{ij} = -z^{-\tau_{ji}}\ (j \sim i), @f]
/// the characteristic polynomial of CalcReducedCompanionMatrix, computed by evaluating the N x N
/// determinant at the M-th roots of unity (M = degree + 1) and an inverse DFT.
Eigen::VectorXd CalcConstantDelayCharPoly(const Topology& topology, const Gains& gains,
                                          double sigma_s, const ConstantDelays& delays);

/// Schur–Cohn test: true iff every root of sum_m coeffs[m] z^m (ascending, coeffs.tail != 0) lies
/// in |z| < radius. Each step checks |a_0| < |a_d| and replaces p by (a_d p - a_0 p*) / z, where
/// p*(z) = z^d p(1/z) is the reversed polynomial.
bool IsSchurStable(const Eigen::VectorXd& coeffs, double radius = 1.0);

/// rho(Phi) for a constant assignment (with every base link alive), from the eigenvalues of the
/// reduced companion matrix (equivalently of Phi built for tau_m = the largest delay used), via
/// two exact reductions with the same non-zero spectrum: on a regular graph with equal internal
/// delays a and equal channel delays b, W = V diag(mu) V^T splits the determinant of
/// CalcConstantDelayCharPoly into one scalar factor per adjacency eigenvalue mu,
/// (z-1)^2 + sigma (sigma k1 - k2 + k2 z) ((1 + d) z^-a - mu z^-b), a companion of size
/// max(a, b) + 2 per mode (on a ring mu = 2 cos(2 pi s / N)); otherwise the companion keeps of
/// each agent j only the lags 0..D_j + 1 with D_j the largest delay x_j is read with (the lags
/// nobody reads only add zero eigenvalues).
double CalcConstantDelaySpectralRadius(const Topology& topology, const Gains& gains, double sigma_s,
                                       const ConstantDelays& delays);

/// The automorphisms of the base graph as agent permutations perm[i] = image of i, by an exhaustive
/// backtracking search (vertices in breadth-first order, each extension checked for degree and
/// adjacency to every mapped vertex), so the result is the full group, as brute force over all
/// N! permutations would give. If the group has more than max_group_order elements, only the
/// identity is returned (the reductions would then cost more than they save). An assignment and
/// its image under an automorphism give permutation-similar Phi matrices: the same spectrum.
std::vector<std::vector<int>> CalcGraphAutomorphisms(const Topology& topology,
                                                     int max_group_order = 5040);

/// Which delays vary in a margin scan (the others are 0).
enum class DelayClass { kInternal, kChannel, kBoth };
std::string DelayClassName(DelayClass c);  ///< "internal", "channel", "both"

struct DelayMarginOptions {
  int tau_cap = 8;  ///< scan tau = 0..tau_cap; the margin is reported as >= tau_cap if all stable
  /// Exhaustive when the number of canonical (automorphism-reduced) new assignments at a tau is at
  /// most this, and the raw enumeration is at most raw_factor times this; else sampled.
  double exhaustive_budget = 2e5;
  double raw_factor = 64.0;
  int max_samples = 4000;           ///< random assignments per tau when sampling
  int min_samples = 4;              ///< ... at least this many, whatever their cost
  double sample_work_budget = 2e9;  ///< estimated flops per tau spent on random samples
  std::uint64_t seed = 1;           ///< for the sampled search
  int max_group_order = 5040;       ///< see CalcGraphAutomorphisms
  /// Exact shortcuts for rho (same non-zero spectrum, see CalcConstantDelaySpectralRadius): per
  /// Laplacian mode for equal delays on a regular graph, else the companion of the lags read.
  /// Off: the full reduced companion of dimension N (L + 2) (the general path, a benchmark peer).
  bool use_structure = true;
  /// Rings (one cycle, N >= 3) with at least this many agents use RingDelayRadiusSolver (with
  /// use_structure): a winding count where a stable / unstable verdict suffices, Radius where a
  /// rho is needed, the dense path where the count is unreliable or Radius does not converge.
  int ring_solver_min_agents = 64;
  double ring_rel_tol = 1e-10;      ///< Radius tolerance on the ring path
  bool ring_radius_by_cost = true;  ///< false: Radius even where dense eigenvalues are cheaper
  std::function<void(const std::string&)> progress;  ///< optional progress lines
};

/// The verdict for one delay bound tau (assignments with max delay exactly tau; smaller ones were
/// settled at smaller tau).
struct TauVerdict {
  int tau = 0;
  bool stable = true;
  /// How the verdict was reached: "exhaustive" (every canonical assignment checked: a proof),
  /// "structured" (an unstable structured assignment: a counterexample), "sampled" (structured +
  /// random + local search; a stable verdict is then not a proof), "winding" (every canonical
  /// assignment checked, some only by RingDelayRadiusSolver's sampled winding count: not a proof).
  std::string method;
  double raw_assignments = 0.0;        ///< (tau+1)^k - tau^k
  double canonical_assignments = 0.0;  ///< orbits under the automorphism group (Burnside)
  std::int64_t evaluated = 0;          ///< assignments whose verdict was computed
  /// The largest exact rho among the structured families at this tau.
  double worst_structured_rho = 0.0;
  /// The largest rho found and its assignment: over the structured families, and for an unstable
  /// tau over everything evaluated (every canonical assignment if worst_is_global).
  double worst_rho = 0.0;
  ConstantDelays worst;
  bool worst_is_global = false;
  /// Ring path: assignments whose "rho below the threshold" rests on a winding count alone, and
  /// counts or radii that fell back to dense eigenvalues, and Radius calls.
  std::int64_t winding_verdicts = 0;
  std::int64_t ring_fallbacks = 0;
  std::int64_t ring_radii = 0;
};

struct DelayMarginResult {
  DelayClass delay_class = DelayClass::kInternal;
  /// Largest tau with every assignment of delays <= tau stable (-1 if tau = 0 is unstable);
  /// equals tau_cap if cap_hit.
  int margin = -1;
  bool cap_hit = false;
  /// True if every stable tau <= margin was settled exhaustively (otherwise the margin is an upper
  /// estimate: a sampled search may have missed an unstable assignment).
  bool proven = false;
  int group_order = 1;             ///< automorphisms used
  std::string deciding_method;     ///< method at tau = margin + 1 (or at the cap)
  double worst_rho_at_next = 0.0;  ///< worst rho found at margin + 1 (at the cap if cap_hit)
  ConstantDelays worst_at_next;
  std::vector<TauVerdict> per_tau;
};

/// Scans tau = 0, 1, ..., stopping at the first unstable tau or at options.tau_cap. At each tau the
/// structured families (uniform, one agent / channel delayed, all inputs of one agent delayed, ...)
/// are checked first with exact eigenvalues, then every canonical assignment (lexicographically
/// least in its automorphism orbit) with max delay tau by a Schur–Cohn certificate at radius
/// 1 - 1e-4 on the characteristic polynomial (exact eigenvalues when it cannot certify), or, over
/// budget, a seeded random search with a coordinate-ascent refinement of the worst assignment.
/// On rings of at least options.ring_solver_min_agents agents, RingDelayRadiusSolver's winding
/// count replaces eigenvalues where only "rho below a threshold" matters, and its Radius where a
/// rho is needed (the dense path where either is unreliable); see TauVerdict::method "winding".
DelayMarginResult CalcConstantDelayMargin(const Topology& topology, const Gains& gains,
                                          double sigma_s, DelayClass delay_class,
                                          const DelayMarginOptions& options = {});

}  // namespace skein::core

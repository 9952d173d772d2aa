#pragma once
/// @file
/// Mean-square stability under random links and delays: the exact second-moment operator
/// T(Q) = E[Phi Q Phi^T] (Eq. 19), its spectral radius per tau_m, and the scans' delay laws.

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "skein/core/delay_model.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// Which delay laws a tau_m scan uses.
enum class ScanDelayLaws {
  /// Every internal and channel delay (fixed or uniform in the config) becomes uniform on
  /// {0..tau_m}: "how large a random delay bound does the swarm tolerate?". The default.
  kAllUniform,
  /// Uniform laws become uniform on {0..tau_m}; fixed laws keep their configured value, so the scan
  /// starts at tau_m = the largest fixed delay.
  kKeepFixed,
};
std::string ScanDelayLawsName(ScanDelayLaws laws);  ///< "all_uniform" or "keep_fixed"

/// The smallest tau_m a scan can use: 0, or the largest fixed delay for kKeepFixed.
int MinScanTau(const SwarmSpec& spec, ScanDelayLaws laws);

/// A copy of `spec` with the scan's delay laws and t_m set so that tau_m() == tau_m. Drawing it
/// with NetworkProcess gives exactly the realisations the scan analyses assume.
/// @throws std::invalid_argument if tau_m < MinScanTau(spec, laws).
SwarmSpec MakeDelayScanSpec(const SwarmSpec& spec, int tau_m, ScanDelayLaws laws);

/// T(Q) = E[Phi Q Phi^T] for one axis, Phi = Phi(t) of Eq. 14 over a state of dimension
/// n = 2N(tau_m+1), with links i.i.d. Bernoulli(p_e) per step and delays independent with the laws
/// of `delays`. Writing Phi = C + sum_a c_a M_a over the atoms a = (row agent i, source agent j,
/// lag l), with M_a = e_i e_(l,j)^T (x) (sigma B K) = u_i g_a^T (u_i the velocity row of agent i,
/// g_a = sigma (k1 e_pos(l,j) + k2 e_vel(l,j))), and the random scalars
///   c_(i,i,l) = -(1 + d_i) [tau_ii = l],   c_(i,j,l) = w_ij [tau_ji = l]  (j ~ i),
/// @f[ T(Q) = CQC^T + \sum_a E[c_a](CQM_a^T + M_aQC^T) + \sum_{a,b} E[c_ac_b]\,M_aQM_b^T. @f]
/// The moments follow from independence: E[w_e w_f] = p_e if e == f else p_e p_f;
/// E[[tau = l][tau' = l']] = [l == l'] P(l) for the same delay variable, else P(l) P'(l');
/// d_i = sum of the w_e at i, so E[(1+d_i)(1+d_k)] and E[(1+d_i) w_f] expand over shared links.
///
/// kReduced uses the same atoms and moments on the consistent state y(t) = [x(t+1); x(t); ...;
/// x(t-tau_m)] of dimension N(tau_m+2) (velocities eliminated, v(t) = (x(t+1) - x(t)) / sigma):
/// y(t+1) = Psi(t) y(t) with u_i = row i and g_a = sigma ((sigma k1 - k2) e_(l+1,j) + k2 e_(l,j)).
/// Phi(t) leaves the consistent subspace v(t-l) = (x(t-l+1) - x(t-l)) / sigma invariant and acts on
/// the quotient as a deterministic nilpotent shift, so T is block triangular with nilpotent blocks
/// besides the one conjugate to the reduced operator: both have the same non-zero spectrum.
class MeanSquareOperator {
 public:
  enum class Representation { kFull, kReduced };

  /// @param link_survival p_e per undirected link (size |E|).
  /// @param delays the delay laws; delays.tau_m() must equal tau_m.
  MeanSquareOperator(const Topology& topology, const Gains& gains, double sigma_s, int tau_m,
                     const DelayModel& delays, const std::vector<double>& link_survival,
                     Representation representation = Representation::kFull);

  Representation representation() const { return representation_; }
  int state_dim() const { return n_; }
  int num_atoms() const { return num_atoms_; }

  /// T(Q) for a symmetric state_dim() x state_dim() matrix Q. The sums over atom pairs are
  /// grouped by delay variable u (all atoms of u share X_u and one delay): with
  /// g_bar_u = sum_l P_u(l) g_(l,j), M = G_bar^T Q G_bar and D_u = sum_l P_u(l) g^T Q g,
  ///   S_ik = sum_{u in i, v in k} E[X_u X_v] M_uv + [i == k] sum_{u in i} E[X_u^2] (D_u - M_uu),
  /// in O(n^2 + n |vars| tau_m) instead of O(atoms^2).
  Eigen::MatrixXd Apply(const Eigen::MatrixXd& q) const;

  /// E[Phi(t)] (or E[Psi(t)] for kReduced).
  Eigen::MatrixXd Mean() const;

  /// The state permutation induced by an agent permutation (perm[i] = image of agent i).
  std::vector<int> StatePermutation(const std::vector<int>& agent_perm) const;

 private:
  // A delay variable u (tau_ii of row agent i, or tau_ji of channel j -> i) with its link part X_u
  // (-(1 + d_i) or w_ij): the atoms of u are c_(i,j,l) = X_u [tau_u = l].
  struct Variable {
    int row;                                    // agent i
    int source;                                 // agent j
    int link_part;                              // i (degree term) or N + edge
    double mean_x;                              // E[X_u]
    std::vector<double> prob;                   // P(tau_u = l), l = 0..tau_m
    std::vector<std::pair<int, double>> g_bar;  // sum_l P(l) g_(l,j), sparse
  };
  struct GEntry {
    int index[2];
    double coef[2];
  };

  Representation representation_;
  int num_agents_;
  int tau_m_;
  int n_;
  int num_atoms_ = 0;
  std::vector<std::vector<std::pair<int, double>>> c_rows_;  // deterministic part C, sparse rows
  std::vector<int> u_row_;                                   // row of u_i per agent
  std::vector<GEntry> g_;                                    // g_(l,j) at index l * N + j
  std::vector<Variable> vars_;
  std::vector<std::vector<int>> vars_of_row_;
  Eigen::MatrixXd exx_;  // E[X X'] by link part
  // Scratch space for Apply (an operator is not shared between threads).
  mutable Eigen::MatrixXd a_, qg_, gqg_;
};

/// The largest-modulus eigenvalue of a linear map by Arnoldi from `start`: the Krylov space grows
/// (full re-orthogonalisation) up to `max_krylov` vectors, with the Ritz values checked at
/// geometrically spaced sizes; it stops when the dominant Ritz value is unchanged (relative tol)
/// between two checks and its residual is at most tol * |theta|. If max_krylov is reached it
/// restarts from the dominant Ritz vector (up to max_restarts times). Clustered spectra can make
/// any Krylov method miss the dominant eigenvalue; the mean-square scan therefore prefers exact
/// dense solves on the symmetry-reduced operator and uses this only beyond dense_limit.
struct DominantEigenvalue {
  double modulus = 0.0;
  double real = 0.0;
  double imag = 0.0;
  double residual = 0.0;  ///< ||A x - theta x|| for the unit Ritz vector x
  bool converged = false;
  int krylov_dim = 0;  ///< size of the last Krylov space
  int restarts = 0;
};
DominantEigenvalue CalcDominantEigenvalue(
    const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*)>& apply,
    const Eigen::VectorXd& start, int max_krylov, int max_restarts, double tol);

/// The matrix of T on the symmetric matrices that are invariant under a group of state
/// permutations (each orbit O of unordered index pairs {a, b} spans B_O = sum over the orbit of
/// E_ab + E_ba, E_aa on the diagonal; column O holds T(B_O) read at one representative of each
/// orbit). If T commutes with the group, rho(T) is attained here: averaging the Perron eigenvector
/// (positive semidefinite, Krein–Rutman) over the group keeps it an eigenvector.
/// `group` must be closed under composition (e.g. all automorphisms); the identity alone gives
/// the plain packed matrix of T on symmetric matrices.
Eigen::MatrixXd CalcInvariantOperatorMatrix(const MeanSquareOperator& op,
                                            const std::vector<std::vector<int>>& group);

struct MeanSquareOptions {
  int tau_cap = 12;  ///< scan tau_m up to this (reported if hit)
  ScanDelayLaws laws = ScanDelayLaws::kAllUniform;
  /// Dense eigen-solve (exact) when the operator's dimension after the reductions is at most this;
  /// Arnoldi otherwise. Arnoldi gives an estimate (see `converged`): clustered spectra, e.g. long
  /// rings where many slow modes share almost the same radius, can make it settle on a
  /// sub-dominant eigenvalue.
  int dense_limit = 700;
  /// Use the reduced (consistent-state) representation and the graph automorphisms that preserve
  /// the link and delay laws (Bernoulli links only). Off: the full Phi operator, no symmetry.
  bool reduce = true;
  /// With reduce: on a symmetric ring (IsSymmetricRing) use the Fourier / rank-2 bisection of
  /// mean_square_ring.h (method "ring_fourier") instead of the dense or Arnoldi solve. Off: the
  /// general path (kept as the reference and as the benchmark's peer).
  bool use_structure = true;
  double tol = 1e-10;  ///< Arnoldi residual tolerance, relative to |theta|
  int max_restarts = 3;
  /// Arnoldi Krylov space size; 0: automatic (about 2e7 doubles of basis, within [30, 400]).
  int max_krylov = 0;
  double ring_tol = 1e-12;  ///< ring_fourier: bisection bracket width relative to the radius
  /// Gilbert–Elliott links: the Markov-jump operator over the 2^|E| joint link states is built
  /// when |E| <= this; otherwise the result is "not available".
  int gilbert_elliott_max_edges = 6;
  std::function<void(const std::string&)> progress;
};

/// rho(T) at one delay bound.
struct MeanSquareRadius {
  int tau_m = 0;
  bool available = true;
  double radius = 0.0;         ///< rho(T); NaN if !available
  std::string method;          ///< "dense", "arnoldi", "ring_fourier" or "not_available"
  std::string representation;  ///< "full" or "reduced"
  int state_dim = 0;           ///< n of the representation used
  int group_order = 1;         ///< state permutations used for the symmetry reduction
  /// Dimension of the eigenproblem solved (ring_fourier: Fourier modes x (tau_m + 2)^2, the
  /// block-diagonal mean part; the secular matrix is 2 x 2).
  long long dimension = 0;
  double residual = 0.0;  ///< Arnoldi only: ||A x - theta x|| of the unit Ritz vector
  /// What `radius` is known to within, and how:
  ///  - "dense": every eigenvalue by the QR algorithm, exact to rounding (error_bound 0);
  ///  - "bracket" (ring_fourier): rho(T) lies in [radius - error_bound, radius + error_bound];
  ///  - "residual" (arnoldi): the Ritz value settled and residual <= tol |theta|; error_bound is
  ///  the
  ///    residual, a bound on the distance to the spectrum only for normal operators, and Arnoldi
  ///    can settle on a sub-dominant eigenvalue of a clustered spectrum.
  std::string bound = "dense";  ///< "none" for an unavailable radius
  double error_bound = 0.0;
  /// False when Arnoldi stopped at its iteration cap without meeting its tolerance: the radius is
  /// then an estimate, and a margin that depends on it is unproven.
  bool converged = true;
};

/// rho(T) for `spec` exactly as given (its delay laws and tau_m). Bernoulli links: T as above
/// (reduced and symmetry-reduced when options.reduce).
/// Gilbert–Elliott links (a Markov chain per link, not i.i.d.): the Markov-jump second-moment
/// operator X_m <- T_m(sum_m' P(m' -> m) X_m') over the joint good/bad states m, with T_m the
/// Bernoulli operator for the survival probabilities of state m; "not_available" when |E| is over
/// options.gilbert_elliott_max_edges.
MeanSquareRadius CalcMeanSquareRadius(const SwarmSpec& spec, const Topology& topology,
                                      const MeanSquareOptions& options = {});

struct MeanSquareScan {
  ScanDelayLaws laws = ScanDelayLaws::kAllUniform;
  std::string link_method;  ///< "bernoulli", "gilbert_elliott_markov_jump" or "not_available"
  std::vector<MeanSquareRadius> per_tau;  ///< index = tau_m; entries below MinScanTau unavailable
  int margin = -1;  ///< largest tau_m with rho(T) < 1 before the first rho >= 1
  bool cap_hit = false;
  /// True iff every radius the margin rests on (tau_m = first .. margin + 1, or .. the cap)
  /// converged and is farther from 1 than its error bound. Otherwise the margin is unproven and
  /// `unproven_tau` lists the tau_m whose verdict (rho < 1 or not) is not established.
  bool margin_proven = true;
  std::vector<int> unproven_tau;
};

/// rho(T) for tau_m = MinScanTau, ..., until the first rho >= 1 or options.tau_cap.
MeanSquareScan ScanMeanSquare(const SwarmSpec& spec, const Topology& topology,
                              const MeanSquareOptions& options = {});

}  // namespace skein::core

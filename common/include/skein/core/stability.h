#pragma once
/// @file
/// Delay-free stability of the error modes (Section III-A, Eq. 9-10, Theorem 1 printed/corrected,
/// Jury region), the mode radii over all link-failure subgraphs, and stable gain suggestions.

#include <array>
#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "skein/core/spectral_bound.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// The two roots of the mode polynomial (paper Eq. 10)
/// @f[ z^2 - (2 - \sigma\lambda k_2) z + (1 - \sigma\lambda k_2 + \sigma^2\lambda k_1) = 0, @f]
/// i.e. the eigenvalues of M(lambda) = [[1, sigma], [-sigma lambda k1, 1 - sigma lambda k2]]:
/// @f[ z = 1 - \tfrac{\sigma\lambda k_2}{2} \pm \sqrt{\tfrac{\sigma^2\lambda^2k_2^2}{4}
///       - \sigma^2\lambda k_1}. @f]
/// The discriminant is sigma^2 lambda (lambda k2^2 - 4 k1): the roots are complex iff
/// k2^2 < 4 k1 / lambda, and then |z|^2 = 1 - sigma lambda (k2 - sigma k1).
std::array<std::complex<double>, 2> CalcModeEigenvalues(const Gains& gains, double sigma_s,
                                                        double lambda);

/// rho(M(lambda)) = max |z| over the two roots of Eq. 10.
double CalcModeSpectralRadius(const Gains& gains, double sigma_s, double lambda);

/// Theorem 1 exactly as printed: 0 < k1, k2 < 1 and sigma k1 < k2 < 4 k1 / (lambda_bar + 1), with
/// lambda_bar the Lemma 1 bound on lambda_max(L) of the base graph. This condition is misprinted
/// (it fails for the paper's own gains k1 = 0.08, k2 = 0.13, sigma = 0.2 on the 4-ring, where
/// lambda_bar = 4 and 4 k1 / 5 = 0.064 < k2), see NOTES.md.
bool CheckTheorem1Printed(const Gains& gains, double sigma_s, double lambda_bar);

/// The sufficient condition that the proof of Theorem 1 actually uses: every mode has complex roots
/// of modulus below one, i.e. k1 > 0, sigma k1 < k2 and k2^2 < 4 k1 / lambda for every lambda that
/// can occur. The last inequality is tightest at the largest lambda, `lambda_top` (an eigenvalue of
/// I + L, so lambda_top = 1 + lambda_max(L)). Then |z|^2 = 1 - sigma lambda (k2 - sigma k1) < 1.
bool CheckTheorem1Corrected(const Gains& gains, double sigma_s, double lambda_top);

/// An open interval (lo, hi); empty when lo >= hi.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
  bool empty() const { return !(lo < hi); }
};

/// The exact (Jury/Schur) delay-free region for k2 given k1: with a1 = -(2 - sigma lambda k2) and
/// a0 = 1 - sigma lambda k2 + sigma^2 lambda k1, both roots lie in |z| < 1 iff
///   1 + a1 + a0 = sigma^2 lambda k1 > 0                   (k1 > 0),
///   1 - a1 + a0 = 4 - 2 sigma lambda k2 + sigma^2 lambda k1 > 0  (k2 < 2/(sigma lambda) + sigma
///   k1/2), |a0| < 1                                              (k2 > sigma k1; a0 > -1 is
///   implied).
/// The upper end is tightest at lambda_top, so the interval is
/// (sigma k1, 2 / (sigma lambda_top) + sigma k1 / 2); it is empty when k1 <= 0.
Interval CalcJuryK2Interval(double k1, double sigma_s, double lambda_top);

/// True iff the gains lie in the Jury region for every lambda in [1, lambda_top].
bool CheckJury(const Gains& gains, double sigma_s, double lambda_top);

/// Up to this many agents the start-up check computes the spectrum of I + L densely (exact,
/// O(N^3)); above it, a sparse enclosure of lambda_top in O(N · degree)
/// (skein/core/spectral_bound.h).
inline constexpr int kDenseSpectrumMaxAgents = 256;

/// CalcOccurringModes' defaults: subgraphs enumerated up to this many edges; grid points otherwise.
inline constexpr int kMaxExhaustiveEdges = 16;
inline constexpr int kIntervalGridPoints = 4001;

/// The eigenvalues lambda of I + L over every graph that the link model can produce.
struct ModeSet {
  enum class Method {
    kBaseGraphOnly,        ///< links never fail: only the base graph occurs
    kExhaustiveSubgraphs,  ///< all 2^|E| subsets of alive links were enumerated
    kIntervalBound,        ///< [1, 1 + lambda_max(L_base)]: endpoints, a grid, base eigenvalues
    /// N > dense limit: [1, upper bound on lambda_top], endpoints and a grid (no eigenvalues
    /// computed); a superset of the lambdas that occur.
    kSparseIntervalBound,
  };
  /// How lambda_top was found.
  enum class TopMethod {
    kDenseEigen,       ///< every eigenvalue of the N x N matrix I + L (exact to rounding)
    kSparseEnclosure,  ///< lambda_top_lower <= lambda_top(true) <= lambda_top (spectral_bound.h)
  };
  Method method = Method::kExhaustiveSubgraphs;
  TopMethod top_method = TopMethod::kDenseEigen;
  std::vector<double> lambdas;        ///< ascending, de-duplicated (to 1e-12)
  double lambda_max_laplacian = 0.0;  ///< lambda_top - 1
  /// 1 + lambda_max(L_base): the largest lambda that occurs (dense), or a certified upper bound on
  /// it (sparse). Every verdict computed at lambda_top is therefore sound.
  double lambda_top = 1.0;
  double lambda_top_lower = 1.0;  ///< certified lower bound on lambda_top (= it when dense)
  LambdaTopEnclosure enclosure;   ///< the sparse bounds and estimate (sparse only)
};

/// "base_graph_only", "exhaustive_subgraphs", "interval_bound" or "sparse_interval_bound".
std::string ModeSetMethodName(ModeSet::Method method);
/// "dense_eigen" or "sparse_enclosure".
std::string TopMethodName(ModeSet::TopMethod method);

/// Collects the lambdas of every occurring graph. Links never fail when the model is Bernoulli with
/// p >= 1 (or Gilbert–Elliott with p_good, p_bad >= 1); then only the base graph occurs. Otherwise
/// every subset of alive links can occur: enumerated when |E| <= max_exhaustive_edges, else bounded
/// by the interval [1, 1 + lambda_max(L_base)] (removing links never raises lambda_max), sampled at
/// the endpoints, on a uniform grid of `interval_grid_points` and at the base eigenvalues.
/// With more than `dense_max_agents` agents no eigenvalue is computed: lambda_top is enclosed by
/// EncloseLambdaTop in O(N · degree) and the lambdas are the grid on [1, upper bound]
/// (kSparseIntervalBound), whatever the link model.
ModeSet CalcOccurringModes(const Topology& topology, const LinkModelSpec& link,
                           int max_exhaustive_edges = kMaxExhaustiveEdges,
                           int interval_grid_points = kIntervalGridPoints,
                           int dense_max_agents = kDenseSpectrumMaxAgents);

/// The largest mode spectral radius over a ModeSet, and where it occurs.
struct ModeRadius {
  double rho_max = 0.0;
  double lambda_at_max = 1.0;
};
ModeRadius CalcMaxModeRadius(const Gains& gains, double sigma_s, const ModeSet& modes);

/// A suggested delay-free stable gain and its worst mode radius.
struct GainSuggestion {
  Gains gains;
  double rho_max = 0.0;
  std::string method;  ///< "k2_line_search" (k1 kept) or "k1_k2_grid_search"
};

/// Suggests gains that make every mode in `modes` Schur stable. If k1 > 0, keeps k1 and picks k2
/// inside the Jury interval minimising the worst mode radius (a grid of the open interval, then a
/// golden-section refinement around the best grid point). Otherwise (or if that fails) searches a
/// 2-D grid over 0 < k1 < min(1, 4 / (sigma^2 lambda_top)) and k2 inside each Jury interval.
/// Returns nullopt only if no stable gain was found.
std::optional<GainSuggestion> SuggestStableGains(const Gains& gains, double sigma_s,
                                                 const ModeSet& modes);

/// The Jury verdict from an enclosure of lambda_top: the region shrinks as lambda_top grows, so
/// the gains are stable if they pass at the upper bound, unstable if they fail at the lower bound,
/// and undecided in between (only possible for the sparse enclosure).
enum class JuryVerdict { kStable, kUnstable, kUndecided };
JuryVerdict DecideJury(const Gains& gains, double sigma_s, const ModeSet& modes);
/// "stable", "unstable" or "undecided".
std::string JuryVerdictName(JuryVerdict verdict);

/// All delay-free verdicts for one scenario.
struct DelayFreeReport {
  double lemma1_bound = 0.0;  ///< Lemma 1 bound on lambda_max(L) of the base graph
  /// lambda_max(L) of the base graph: exact (dense), or a certified upper bound (sparse; see
  /// modes.top_method and modes.enclosure).
  double lambda_max_laplacian = 0.0;
  bool theorem1_printed_holds = false;
  bool theorem1_corrected_holds = false;
  /// The corrected condition with the Lemma 1 estimate lambda_bar + 1 in place of lambda_top.
  bool theorem1_corrected_lemma1_holds = false;
  bool jury_stable = false;  ///< jury_verdict == kStable
  JuryVerdict jury_verdict = JuryVerdict::kUnstable;
  Interval jury_k2_interval;  ///< at modes.lambda_top: every k2 inside is certified stable
  /// At modes.lambda_top_lower: every k2 outside is certainly unstable (= jury_k2_interval when
  /// dense).
  Interval jury_k2_interval_outer;
  ModeSet modes;
  ModeRadius mode_radius;
  std::optional<GainSuggestion> suggestion;  ///< set only when !jury_stable
};

DelayFreeReport AnalyzeDelayFree(const SwarmSpec& spec, const Topology& topology,
                                 int dense_max_agents = kDenseSpectrumMaxAgents);

}  // namespace skein::core

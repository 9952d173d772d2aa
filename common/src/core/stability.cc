#include "skein/core/stability.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace skein::core {
namespace {

constexpr double kLambdaDedupTolerance = 1e-12;

void SortUnique(std::vector<double>* v) {
  std::sort(v->begin(), v->end());
  std::vector<double> out;
  for (const double x : *v) {
    if (out.empty() || x - out.back() > kLambdaDedupTolerance) out.push_back(x);
  }
  *v = std::move(out);
}

bool LinksNeverFail(const LinkModelSpec& link) {
  if (link.kind == LinkModelSpec::Kind::kBernoulli) return link.p >= 1.0;
  return link.p_good >= 1.0 && link.p_bad >= 1.0;
}

double WorstRadius(const Gains& gains, double sigma_s, const std::vector<double>& lambdas) {
  double worst = 0.0;
  for (const double l : lambdas) worst = std::max(worst, CalcModeSpectralRadius(gains, sigma_s, l));
  return worst;
}

// Minimises the worst mode radius over k2 in the open interval (lo, hi) for fixed k1.
GainSuggestion LineSearchK2(double k1, double sigma_s, const Interval& interval,
                            const std::vector<double>& lambdas) {
  constexpr int kGrid = 2001;
  const double width = interval.hi - interval.lo;
  GainSuggestion best;
  best.rho_max = std::numeric_limits<double>::infinity();
  int best_k = 0;
  for (int k = 1; k < kGrid; ++k) {  // strictly inside
    const Gains g{k1, interval.lo + width * k / kGrid};
    const double r = WorstRadius(g, sigma_s, lambdas);
    if (r < best.rho_max) {
      best = {g, r, "k2_line_search"};
      best_k = k;
    }
  }
  // Golden-section refinement on the bracket around the best grid point (the worst radius is a
  // maximum of continuous functions; the refinement only ever keeps an improvement).
  double a = interval.lo + width * (best_k - 1) / kGrid;
  double b = interval.lo + width * (best_k + 1) / kGrid;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - phi * (b - a), d = a + phi * (b - a);
  double fc = WorstRadius({k1, c}, sigma_s, lambdas), fd = WorstRadius({k1, d}, sigma_s, lambdas);
  for (int it = 0; it < 60; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc, c = b - phi * (b - a), fc = WorstRadius({k1, c}, sigma_s, lambdas);
    } else {
      a = c, c = d, fc = fd, d = a + phi * (b - a), fd = WorstRadius({k1, d}, sigma_s, lambdas);
    }
  }
  const double k2 = 0.5 * (a + b);
  const double r = WorstRadius({k1, k2}, sigma_s, lambdas);
  if (r < best.rho_max && k2 > interval.lo && k2 < interval.hi)
    best = {{k1, k2}, r, "k2_line_search"};
  return best;
}

}  // namespace

std::array<std::complex<double>, 2> CalcModeEigenvalues(const Gains& gains, double sigma_s,
                                                        double lambda) {
  // Eq. 10: z = 1 - s l k2 / 2 +- sqrt(s^2 l^2 k2^2 / 4 - s^2 l k1).
  const double centre = 1.0 - 0.5 * sigma_s * lambda * gains.k2;
  const double disc = 0.25 * sigma_s * sigma_s * lambda * lambda * gains.k2 * gains.k2 -
                      sigma_s * sigma_s * lambda * gains.k1;
  const std::complex<double> root = std::sqrt(std::complex<double>(disc, 0.0));
  return {centre + root, centre - root};
}

double CalcModeSpectralRadius(const Gains& gains, double sigma_s, double lambda) {
  const auto z = CalcModeEigenvalues(gains, sigma_s, lambda);
  return std::max(std::abs(z[0]), std::abs(z[1]));
}

bool CheckTheorem1Printed(const Gains& gains, double sigma_s, double lambda_bar) {
  const bool unit = gains.k1 > 0.0 && gains.k1 < 1.0 && gains.k2 > 0.0 && gains.k2 < 1.0;
  return unit && sigma_s * gains.k1 < gains.k2 && gains.k2 < 4.0 * gains.k1 / (lambda_bar + 1.0);
}

bool CheckTheorem1Corrected(const Gains& gains, double sigma_s, double lambda_top) {
  return gains.k1 > 0.0 && sigma_s * gains.k1 < gains.k2 &&
         gains.k2 * gains.k2 < 4.0 * gains.k1 / lambda_top;
}

Interval CalcJuryK2Interval(double k1, double sigma_s, double lambda_top) {
  if (!(k1 > 0.0)) return {0.0, 0.0};
  return {sigma_s * k1, 2.0 / (sigma_s * lambda_top) + 0.5 * sigma_s * k1};
}

bool CheckJury(const Gains& gains, double sigma_s, double lambda_top) {
  const Interval in = CalcJuryK2Interval(gains.k1, sigma_s, lambda_top);
  return !in.empty() && gains.k2 > in.lo && gains.k2 < in.hi;
}

std::string ModeSetMethodName(ModeSet::Method method) {
  switch (method) {
    case ModeSet::Method::kBaseGraphOnly:
      return "base_graph_only";
    case ModeSet::Method::kExhaustiveSubgraphs:
      return "exhaustive_subgraphs";
    case ModeSet::Method::kIntervalBound:
      return "interval_bound";
    case ModeSet::Method::kSparseIntervalBound:
      return "sparse_interval_bound";
  }
  return "unknown";
}

std::string TopMethodName(ModeSet::TopMethod method) {
  return method == ModeSet::TopMethod::kDenseEigen ? "dense_eigen" : "sparse_enclosure";
}

ModeSet CalcOccurringModes(const Topology& topology, const LinkModelSpec& link,
                           int max_exhaustive_edges, int interval_grid_points,
                           int dense_max_agents) {
  ModeSet set;
  const int points = std::max(2, interval_grid_points);
  if (topology.num_agents() > dense_max_agents) {
    set.method = ModeSet::Method::kSparseIntervalBound;
    set.top_method = ModeSet::TopMethod::kSparseEnclosure;
    set.enclosure = EncloseLambdaTop(topology);
    set.lambda_top = set.enclosure.upper;
    set.lambda_top_lower = set.enclosure.lower;
    set.lambda_max_laplacian = set.lambda_top - 1.0;
    for (int k = 0; k < points; ++k) {
      set.lambdas.push_back(1.0 + set.lambda_max_laplacian * k / (points - 1));
    }
    SortUnique(&set.lambdas);
    return set;
  }
  const Eigen::VectorXd base = topology.CalcShiftedLaplacianEigenvalues();
  set.lambda_top = base.maxCoeff();
  set.lambda_top_lower = set.lambda_top;
  set.lambda_max_laplacian = set.lambda_top - 1.0;
  const int num_edges = topology.num_edges();
  if (LinksNeverFail(link) || num_edges == 0) {
    set.method = ModeSet::Method::kBaseGraphOnly;
    set.lambdas.assign(base.data(), base.data() + base.size());
  } else if (num_edges <= max_exhaustive_edges) {
    set.method = ModeSet::Method::kExhaustiveSubgraphs;
    std::vector<std::uint8_t> alive(num_edges);
    const std::uint64_t subsets = std::uint64_t{1} << num_edges;
    for (std::uint64_t mask = 0; mask < subsets; ++mask) {
      for (int e = 0; e < num_edges; ++e) alive[e] = (mask >> e) & 1U;
      const Eigen::VectorXd ev = topology.CalcShiftedLaplacianEigenvalues(alive);
      set.lambdas.insert(set.lambdas.end(), ev.data(), ev.data() + ev.size());
      if (set.lambdas.size() > 4096) SortUnique(&set.lambdas);
    }
  } else {
    set.method = ModeSet::Method::kIntervalBound;
    for (int k = 0; k < points; ++k) {
      set.lambdas.push_back(1.0 + set.lambda_max_laplacian * k / (points - 1));
    }
    set.lambdas.insert(set.lambdas.end(), base.data(), base.data() + base.size());
  }
  SortUnique(&set.lambdas);
  return set;
}

ModeRadius CalcMaxModeRadius(const Gains& gains, double sigma_s, const ModeSet& modes) {
  ModeRadius out;
  out.rho_max = -1.0;
  for (const double l : modes.lambdas) {
    const double r = CalcModeSpectralRadius(gains, sigma_s, l);
    if (r > out.rho_max) out = {r, l};
  }
  return out;
}

std::optional<GainSuggestion> SuggestStableGains(const Gains& gains, double sigma_s,
                                                 const ModeSet& modes) {
  const double top = modes.lambda_top;
  if (gains.k1 > 0.0) {
    const Interval in = CalcJuryK2Interval(gains.k1, sigma_s, top);
    if (!in.empty()) {
      const GainSuggestion s = LineSearchK2(gains.k1, sigma_s, in, modes.lambdas);
      if (s.rho_max < 1.0) return s;
    }
  }
  // 2-D search: k1 on a geometric grid below min(1, 4 / (sigma^2 top)) (beyond which the Jury
  // interval is empty), k2 on a grid strictly inside each Jury interval.
  const double k1_max = std::min(1.0, 4.0 / (sigma_s * sigma_s * top));
  constexpr int kK1 = 120, kK2 = 200;
  std::optional<GainSuggestion> best;
  for (int a = 1; a <= kK1; ++a) {
    const double k1 = k1_max * std::pow(1e-4, 1.0 - static_cast<double>(a) / (kK1 + 1));
    const Interval in = CalcJuryK2Interval(k1, sigma_s, top);
    if (in.empty()) continue;
    for (int b = 1; b < kK2; ++b) {
      const Gains g{k1, in.lo + (in.hi - in.lo) * b / kK2};
      const double r = WorstRadius(g, sigma_s, modes.lambdas);
      if (r < 1.0 && (!best || r < best->rho_max)) best = GainSuggestion{g, r, "k1_k2_grid_search"};
    }
  }
  return best;
}

JuryVerdict DecideJury(const Gains& gains, double sigma_s, const ModeSet& modes) {
  if (CheckJury(gains, sigma_s, modes.lambda_top)) return JuryVerdict::kStable;
  if (!CheckJury(gains, sigma_s, modes.lambda_top_lower)) return JuryVerdict::kUnstable;
  return JuryVerdict::kUndecided;
}

std::string JuryVerdictName(JuryVerdict verdict) {
  switch (verdict) {
    case JuryVerdict::kStable:
      return "stable";
    case JuryVerdict::kUnstable:
      return "unstable";
    case JuryVerdict::kUndecided:
      return "undecided";
  }
  return "unknown";
}

DelayFreeReport AnalyzeDelayFree(const SwarmSpec& spec, const Topology& topology,
                                 int dense_max_agents) {
  DelayFreeReport r;
  r.lemma1_bound = topology.CalcLemma1Bound();
  r.modes = CalcOccurringModes(topology, spec.link, kMaxExhaustiveEdges, kIntervalGridPoints,
                               dense_max_agents);
  r.lambda_max_laplacian = r.modes.lambda_max_laplacian;
  r.theorem1_printed_holds = CheckTheorem1Printed(spec.gains, spec.sigma_s, r.lemma1_bound);
  r.theorem1_corrected_holds = CheckTheorem1Corrected(spec.gains, spec.sigma_s, r.modes.lambda_top);
  r.theorem1_corrected_lemma1_holds =
      CheckTheorem1Corrected(spec.gains, spec.sigma_s, r.lemma1_bound + 1.0);
  r.jury_verdict = DecideJury(spec.gains, spec.sigma_s, r.modes);
  r.jury_stable = r.jury_verdict == JuryVerdict::kStable;
  r.jury_k2_interval = CalcJuryK2Interval(spec.gains.k1, spec.sigma_s, r.modes.lambda_top);
  r.jury_k2_interval_outer =
      CalcJuryK2Interval(spec.gains.k1, spec.sigma_s, r.modes.lambda_top_lower);
  r.mode_radius = CalcMaxModeRadius(spec.gains, spec.sigma_s, r.modes);
  if (!r.jury_stable) r.suggestion = SuggestStableGains(spec.gains, spec.sigma_s, r.modes);
  return r;
}

}  // namespace skein::core

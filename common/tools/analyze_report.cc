#include "common/tools/analyze_report.h"

#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "skein/cli/app.h"
#include "skein/config/load.h"
#include "skein/core/topology.h"

namespace skein::tools {
namespace {

using core::ConstantDelays;
using core::DelayClass;
using core::DelayMarginResult;
using core::Edge;
using core::Topology;
using nlohmann::json;

constexpr DelayClass kClasses[] = {DelayClass::kInternal, DelayClass::kChannel, DelayClass::kBoth};
constexpr int kMaxCount = 1'000'000'000;

// A number >= 0 (infinity allowed: always exhaustive); refuses NaN, which passes CLI::Range.
const CLI::Validator kNonNegativeNumber(
    [](std::string& text) -> std::string {
      double v = 0.0;
      if (!CLI::detail::lexical_cast(text, v) || !(v >= 0.0)) {
        return "must be a number >= 0, not '" + text + "'";
      }
      return {};
    },
    "NONNEGATIVE");

void Progress(const std::string& line) { spdlog::info("{}", line); }

class Stopwatch {
 public:
  double Lap() {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return s;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// Calls fn(from, to, channel id) for both directions of every base link, in edge order.
template <class F>
void ForEachChannel(const std::vector<Edge>& edges, F&& fn) {
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    const Edge& ed = edges[static_cast<std::size_t>(e)];
    fn(ed.i, ed.j, Topology::ChannelId(e, ed.i, ed.j));
    fn(ed.j, ed.i, Topology::ChannelId(e, ed.j, ed.i));
  }
}

// "internal [0 0 3 0], channel 1->2:3 2->1:0 ..." with 1-based agents.
std::string Describe(const std::vector<Edge>& edges, const ConstantDelays& d) {
  std::ostringstream os;
  os << "internal [";
  for (std::size_t i = 0; i < d.internal.size(); ++i) os << (i ? " " : "") << d.internal[i];
  os << "]";
  if (d.channel.empty()) return os.str();
  os << ", channel";
  ForEachChannel(edges, [&](int from, int to, int c) {
    os << " " << from + 1 << "->" << to + 1 << ":" << d.channel[static_cast<std::size_t>(c)];
  });
  return os.str();
}

json AssignmentToJson(const std::vector<Edge>& edges, const ConstantDelays& d) {
  json channel = json::array();
  if (!d.channel.empty()) {
    ForEachChannel(edges, [&](int from, int to, int c) {
      channel.push_back(
          {{"from", from + 1}, {"to", to + 1}, {"delay", d.channel[static_cast<std::size_t>(c)]}});
    });
  }
  return {{"internal", d.internal}, {"channel", std::move(channel)}};
}

json MarginToJson(const std::vector<Edge>& edges, const DelayMarginResult& m) {
  json per_tau = json::array();
  for (const auto& v : m.per_tau) {
    per_tau.push_back({{"tau", v.tau},
                       {"stable", v.stable},
                       {"method", v.method},
                       {"raw_assignments", v.raw_assignments},
                       {"canonical_assignments", v.canonical_assignments},
                       {"evaluated", v.evaluated},
                       {"worst_structured_rho", v.worst_structured_rho},
                       {"worst_rho", v.worst_rho},
                       {"winding_verdicts", v.winding_verdicts},
                       {"ring_fallbacks", v.ring_fallbacks},
                       {"ring_radii", v.ring_radii}});
  }
  return {{"margin", m.margin},
          {"cap_hit", m.cap_hit},
          {"proven", m.proven},
          {"deciding_tau", m.per_tau.empty() ? 0 : m.per_tau.back().tau},
          {"deciding_method", m.deciding_method},
          {"worst_rho_at_margin_plus_1", m.worst_rho_at_next},
          {"worst_assignment_at_margin_plus_1", AssignmentToJson(edges, m.worst_at_next)},
          {"automorphism_group_order", m.group_order},
          {"per_tau", std::move(per_tau)}};
}

std::string Fixed(double v, int digits = 6) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

std::string Sci(double v) {
  std::ostringstream os;
  os << std::scientific << std::setprecision(1) << v;
  return os.str();
}

}  // namespace

void AddAnalyzeOptions(CLI::App& app, AnalyzeOptions* o) {
  cli::AddConfigOption(app, &o->config_path)->required();
  app.add_flag("--json", o->json, "write one JSON document to stdout");
  app.add_option("--lyapunov-runs", o->lyapunov_runs,
                 "Monte Carlo runs per tau_m for the Lyapunov exponent")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxCount));
  app.add_option("--lyapunov-steps", o->lyapunov_steps, "steps per Lyapunov run")
      ->capture_default_str()
      ->check(CLI::Range(1, kMaxCount));
  app.add_option("--algorithm1-runs", o->algorithm1_runs,
                 "runs of the paper's (random) Algorithm 1")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxCount));
  app.add_option("--tau-cap", o->tau_cap, "largest constant delay scanned")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxCount));
  app.add_option("--mean-square-cap", o->mean_square_cap,
                 "largest tau_m for the mean-square and Lyapunov scans")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxCount));
  app.add_option("--exhaustive-budget", o->exhaustive_budget,
                 "canonical constant-delay assignments per tau before sampling")
      ->capture_default_str()
      ->check(kNonNegativeNumber);
  app.add_option("--dense-limit", o->dense_limit,
                 "mean square: largest reduced operator solved densely (exact)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxCount));
  app.add_flag("--keep-fixed-delays", o->keep_fixed_delays,
               "keep fixed delay laws in the tau_m scans (default: all uniform)");
  app.add_option("--seed", o->seed,
                 "seed of the Monte Carlo and sampled parts (default: the config's seed)");
  app.add_flag("--skip-monte-carlo", o->skip_monte_carlo,
               "skip the Lyapunov exponents and Algorithm 1");
  app.add_flag(
      "--general-path", o->general_path,
      "no structured fast paths (ring Fourier mean square, per-mode and compact constant-delay "
      "companions): the general solvers only");
  app.add_option("--arnoldi-max-krylov", o->arnoldi_max_krylov,
                 "mean square: Arnoldi Krylov space size (0: automatic)")
      ->capture_default_str()
      ->check(CLI::Range(0, kMaxCount));
}

Report BuildReport(const AnalyzeOptions& o) {
  Report r;
  r.config = o.config_path;
  r.spec = config::LoadSwarmSpec(o.config_path);
  r.monte_carlo = !o.skip_monte_carlo;
  const std::uint64_t seed = o.seed.value_or(r.spec.seed);
  const auto laws =
      o.keep_fixed_delays ? core::ScanDelayLaws::kKeepFixed : core::ScanDelayLaws::kAllUniform;
  try {
    const Topology topology(r.spec.num_agents, r.spec.edges);
    Stopwatch total, lap;

    // An analysis tool: the exact dense spectrum at every N (the start-up gate bounds it sparsely).
    r.delay_free = core::AnalyzeDelayFree(r.spec, topology, core::kMaxAgents);
    r.timings.emplace_back("delay_free", lap.Lap());

    r.margin_options.tau_cap = o.tau_cap;
    r.margin_options.exhaustive_budget = o.exhaustive_budget;
    r.margin_options.seed = seed;
    r.margin_options.use_structure = !o.general_path;
    r.margin_options.progress = Progress;
    for (const DelayClass c : kClasses) {
      r.margins.push_back(core::CalcConstantDelayMargin(topology, r.spec.gains, r.spec.sigma_s, c,
                                                        r.margin_options));
    }
    r.timings.emplace_back("constant_delay_margin", lap.Lap());

    core::MeanSquareOptions ms;
    ms.tau_cap = o.mean_square_cap;
    ms.dense_limit = o.dense_limit;
    ms.laws = laws;
    ms.use_structure = !o.general_path;
    ms.max_krylov = o.arnoldi_max_krylov;
    ms.progress = Progress;
    r.mean_square = core::ScanMeanSquare(r.spec, topology, ms);
    r.timings.emplace_back("mean_square", lap.Lap());

    if (r.monte_carlo) {
      core::LyapunovOptions lo;
      lo.runs = o.lyapunov_runs;
      lo.steps = o.lyapunov_steps;
      lo.seed = seed;
      lo.tau_cap = o.mean_square_cap;
      lo.laws = laws;
      lo.progress = Progress;
      r.lyapunov = core::ScanLyapunov(r.spec, topology, lo);
      r.timings.emplace_back("lyapunov", lap.Lap());

      core::Algorithm1Options ao;
      ao.runs = o.algorithm1_runs;
      ao.seed = seed;
      ao.laws = laws;
      ao.progress = Progress;
      r.algorithm1 = core::RunAlgorithm1(r.spec, topology, ao);
      r.timings.emplace_back("algorithm1", lap.Lap());
    }
    r.timings.emplace_back("total", total.Lap());
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(o.config_path, 0, 0, "",
                              std::string("invalid scenario: ") + e.what());
  }
  return r;
}

void PrintText(const Report& r, std::ostream& out) {
  const auto& s = r.spec;
  const auto& df = r.delay_free;
  out << "skein-analyze: " << r.config << " (" << s.name << ")\n"
      << "  N = " << s.num_agents << ", |E| = " << s.edges.size() << ", sigma = " << s.sigma_s
      << " s, K = [" << s.gains.k1 << ", " << s.gains.k2 << "], tau_m(config) = " << s.tau_m()
      << "\n\n";
  out << "Delay-free (Section III-A)\n"
      << "  lambda_max(L) = " << Fixed(df.lambda_max_laplacian)
      << ", Lemma 1 bound = " << Fixed(df.lemma1_bound) << "\n"
      << "  Theorem 1 as printed (s k1 < k2 < 4 k1 / (lambda_bar + 1)): "
      << (df.theorem1_printed_holds ? "holds" : "FAILS") << "\n"
      << "  corrected (s k1 < k2, k2^2 < 4 k1 / lambda for every lambda): "
      << (df.theorem1_corrected_holds ? "holds" : "fails") << "\n"
      << "  Jury region (k1 > 0, " << Fixed(df.jury_k2_interval.lo) << " < k2 < "
      << Fixed(df.jury_k2_interval.hi) << "): " << (df.jury_stable ? "stable" : "UNSTABLE") << "\n"
      << "  max mode spectral radius = " << Fixed(df.mode_radius.rho_max)
      << " at lambda = " << Fixed(df.mode_radius.lambda_at_max) << " ("
      << core::ModeSetMethodName(df.modes.method) << ", " << df.modes.lambdas.size()
      << " lambdas)\n";
  if (df.suggestion) {
    out << "  suggested gains: k1 = " << df.suggestion->gains.k1
        << ", k2 = " << df.suggestion->gains.k2 << " (max mode rho "
        << Fixed(df.suggestion->rho_max) << ", " << df.suggestion->method << ")\n";
  } else if (!df.jury_stable) {
    out << "  no stable gain found\n";
  }
  out << "\nWorst-case constant delays, every link alive (rho(Phi) < 1 for every assignment)\n";
  for (const auto& m : r.margins) {
    out << "  " << std::left << std::setw(9) << core::DelayClassName(m.delay_class) << std::right
        << " margin " << (m.cap_hit ? ">= " : "") << m.margin << " steps ("
        << (m.proven ? "proven exhaustively" : "stable taus partly sampled: not a proof") << "; ";
    if (m.cap_hit) {
      out << "cap " << r.margin_options.tau_cap << " hit, worst rho at cap "
          << Fixed(m.worst_rho_at_next);
    } else {
      out << "tau = " << m.margin + 1 << " unstable by " << m.deciding_method << ", worst rho "
          << Fixed(m.worst_rho_at_next) << " for " << Describe(s.edges, m.worst_at_next);
    }
    out << ")\n    per tau:";
    for (const auto& v : m.per_tau) {
      out << " " << v.tau << ":" << (v.stable ? "ok" : "UNSTABLE") << "/" << v.method;
    }
    out << "\n";
  }
  out << "\nMean-square stability, rho(T) of Q -> E[Phi Q Phi^T] (dense = exact, delays "
      << core::ScanDelayLawsName(r.mean_square.laws) << " on {0..tau_m}, links "
      << r.mean_square.link_method << ")\n";
  for (const auto& m : r.mean_square.per_tau) {
    if (!m.available) continue;
    out << "  tau_m = " << std::setw(2) << m.tau_m << ": rho(T) = " << Fixed(m.radius, 6) << "  ("
        << m.method << ", dim " << m.dimension;
    if (!m.converged) {
      out << ", NOT converged, residual " << Sci(m.residual);
    } else if (m.bound != "dense") {
      out << ", " << m.bound << " +- " << Sci(m.error_bound);
    }
    out << ")\n";
  }
  out << "  mean-square margin: " << (r.mean_square.cap_hit ? ">= " : "") << r.mean_square.margin;
  if (r.mean_square.margin_proven) {
    out << " (proven: every radius it rests on converged)\n";
  } else if (r.mean_square.unproven_tau.empty()) {
    out << " UNPROVEN (no radius available)\n";
  } else {
    out << " UNPROVEN (not established at tau_m =";
    for (const int t : r.mean_square.unproven_tau) out << " " << t;
    out << ")\n";
  }
  if (r.monte_carlo) {
    out << "\nTop Lyapunov exponent (Monte Carlo, log growth per step, 95% CI)\n";
    for (const auto& l : r.lyapunov) {
      out << "  tau_m = " << std::setw(2) << l.tau_m << ": " << std::showpos << Fixed(l.exponent, 6)
          << std::noshowpos << " +- " << Fixed(l.ci95, 6) << "  (" << l.runs << " runs x "
          << l.steps << " steps)\n";
    }
    out << "\nAlgorithm 1 as printed (RANDOM: " << r.algorithm1.runs << " runs)\n  histogram:";
    for (const auto& [tau, count] : r.algorithm1.histogram) out << " " << tau << ":" << count;
    out << "\n  " << r.algorithm1.note << "\n";
  } else {
    out << "\nMonte Carlo parts (Lyapunov, Algorithm 1) skipped\n";
  }
  out << "\nTimings [s]:";
  for (const auto& [name, t] : r.timings) out << " " << name << " " << Fixed(t, 3);
  out << "\n";
}

json ReportToJson(const Report& r) {
  const auto& df = r.delay_free;
  const auto& edges = r.spec.edges;
  json j = {
      {"config", r.config},
      {"name", r.spec.name},
      {"num_agents", r.spec.num_agents},
      {"num_edges", edges.size()},
      {"sigma_s", r.spec.sigma_s},
      {"gains", {{"k1", r.spec.gains.k1}, {"k2", r.spec.gains.k2}}},
      {"tau_m_config", r.spec.tau_m()},
      {"theorem1_printed_holds", df.theorem1_printed_holds},
      {"theorem1_corrected_holds", df.theorem1_corrected_holds},
      {"theorem1_corrected_lemma1_holds", df.theorem1_corrected_lemma1_holds},
      {"jury_stable", df.jury_stable},
      {"jury_k2_interval", {df.jury_k2_interval.lo, df.jury_k2_interval.hi}},
      {"mode_spectral_radius_max", df.mode_radius.rho_max},
      {"mode_radius_lambda_at_max", df.mode_radius.lambda_at_max},
      {"mode_radius_method", core::ModeSetMethodName(df.modes.method)},
      {"mode_lambda_count", df.modes.lambdas.size()},
      {"lambda_max_laplacian", df.lambda_max_laplacian},
      {"lemma1_bound", df.lemma1_bound},
  };
  if (!df.jury_stable) {
    j["suggested_gains"] = df.suggestion
                               ? json{{"k1", df.suggestion->gains.k1},
                                      {"k2", df.suggestion->gains.k2},
                                      {"mode_spectral_radius_max", df.suggestion->rho_max},
                                      {"method", df.suggestion->method}}
                               : json(nullptr);
  }

  json margin = {{"tau_cap", r.margin_options.tau_cap},
                 {"exhaustive_budget", r.margin_options.exhaustive_budget}};
  json details = json::object();
  for (const auto& m : r.margins) {
    const std::string name = core::DelayClassName(m.delay_class);
    margin[name] = m.margin;
    details[name] = MarginToJson(edges, m);
  }
  margin["details"] = std::move(details);
  j["constant_delay_margin"] = std::move(margin);

  json radius = json::array();
  json per_tau = json::array();
  for (const auto& m : r.mean_square.per_tau) {
    radius.push_back(m.available ? json(m.radius) : json(nullptr));
    per_tau.push_back({{"tau_m", m.tau_m},
                       {"radius", m.radius},
                       {"method", m.method},
                       {"dimension", m.dimension},
                       {"converged", m.converged},
                       {"residual", m.residual},
                       {"bound", m.bound},
                       {"error_bound", m.error_bound}});
  }
  j["mean_square_radius"] = std::move(radius);
  j["mean_square_margin"] = r.mean_square.margin;
  j["mean_square_margin_proven"] = r.mean_square.margin_proven;
  j["mean_square"] = {{"cap_hit", r.mean_square.cap_hit},
                      {"margin_proven", r.mean_square.margin_proven},
                      {"unproven_tau", r.mean_square.unproven_tau},
                      {"delay_laws", core::ScanDelayLawsName(r.mean_square.laws)},
                      {"link_method", r.mean_square.link_method},
                      {"per_tau", std::move(per_tau)}};

  if (r.monte_carlo) {
    json lyapunov = json::array();
    for (const auto& l : r.lyapunov) {
      lyapunov.push_back({{"tau_m", l.tau_m},
                          {"exponent", l.exponent},
                          {"ci95", l.ci95},
                          {"runs", l.runs},
                          {"steps", l.steps}});
    }
    json histogram = json::object();
    for (const auto& [tau, count] : r.algorithm1.histogram) histogram[std::to_string(tau)] = count;
    j["lyapunov"] = std::move(lyapunov);
    j["algorithm1"] = {{"runs", r.algorithm1.runs},
                       {"random", true},
                       {"histogram", std::move(histogram)},
                       {"cap_hits", r.algorithm1.cap_hits},
                       {"note", r.algorithm1.note}};
  } else {
    j["lyapunov"] = nullptr;
    j["algorithm1"] = nullptr;
  }

  json timings = json::object();
  for (const auto& [name, t] : r.timings) timings[name] = t;
  j["timings_s"] = std::move(timings);
  return j;
}

int RunAnalyze(const AnalyzeOptions& options, std::ostream& out) {
  const Report report = BuildReport(options);
  if (options.json) {
    out << ReportToJson(report).dump(-1, ' ', false, json::error_handler_t::replace) << '\n';
  } else {
    PrintText(report, out);
  }
  return cli::kExitOk;
}

int AnalyzeMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<AnalyzeOptions>(
      argc, argv, "skein-analyze",
      "Stability analyses of a skein scenario: Theorem 1 (printed and corrected), Jury, "
      "worst-case constant-delay margins, mean-square radius, Lyapunov exponents and the paper's "
      "Algorithm 1.",
      AddAnalyzeOptions, [](const AnalyzeOptions& o) { return RunAnalyze(o, std::cout); });
}

}  // namespace skein::tools

// skein-analyze: every stability analysis of a scenario file, as a human-readable report or JSON.
// Delay-free verdicts (Theorem 1 printed/corrected, Jury, mode radii), worst-case constant-delay
// margins, the exact mean-square radius per tau_m, Monte Carlo Lyapunov exponents and the paper's
// (randomised) Algorithm 1.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/cli/args.h"
#include "skein/cli/output.h"
#include "skein/config/load.h"
#include "skein/core/algorithm1.h"
#include "skein/core/delay_margin.h"
#include "skein/core/lyapunov.h"
#include "skein/core/mean_square.h"
#include "skein/core/stability.h"
#include "skein/core/topology.h"

namespace {

using skein::core::ConstantDelays;
using skein::core::DelayClass;
using skein::core::DelayMarginResult;
using skein::core::Topology;

constexpr DelayClass kClasses[] = {DelayClass::kInternal, DelayClass::kChannel, DelayClass::kBoth};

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

const auto kStart = std::chrono::steady_clock::now();

// Progress lines on stderr, with the elapsed time.
void Progress(const std::string& line) {
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - kStart).count();
  std::cerr << "skein-analyze [" << std::fixed << std::setprecision(1) << t << " s]: " << line
            << std::defaultfloat << std::endl;
}

// "internal [0 0 3 0], channel 1->2:3 2->1:0 ..." with 1-based agents.
std::string Describe(const Topology& topology, const ConstantDelays& d) {
  std::ostringstream os;
  os << "internal [";
  for (std::size_t i = 0; i < d.internal.size(); ++i) os << (i ? " " : "") << d.internal[i];
  os << "]";
  if (!d.channel.empty()) os << ", channel";
  for (int e = 0; e < topology.num_edges() && !d.channel.empty(); ++e) {
    const auto& ed = topology.edges()[e];
    for (const auto& [from, to] : {std::pair{ed.i, ed.j}, std::pair{ed.j, ed.i}}) {
      os << " " << from + 1 << "->" << to + 1 << ":" << d.channel[Topology::ChannelId(e, from, to)];
    }
  }
  return os.str();
}

void WriteAssignment(skein::cli::JsonWriter& w, const Topology& topology, const ConstantDelays& d) {
  w.BeginObject();
  w.Key("internal");
  w.BeginArray();
  for (const int v : d.internal) w.Integer(v);
  w.EndArray();
  w.Key("channel");
  w.BeginArray();
  for (int e = 0; e < topology.num_edges() && !d.channel.empty(); ++e) {
    const auto& ed = topology.edges()[e];
    for (const auto& [from, to] : {std::pair{ed.i, ed.j}, std::pair{ed.j, ed.i}}) {
      w.BeginObject();
      w.Key("from");
      w.Integer(from + 1);
      w.Key("to");
      w.Integer(to + 1);
      w.Key("delay");
      w.Integer(d.channel[Topology::ChannelId(e, from, to)]);
      w.EndObject();
    }
  }
  w.EndArray();
  w.EndObject();
}

void WriteMargin(skein::cli::JsonWriter& w, const Topology& topology, const DelayMarginResult& m) {
  w.BeginObject();
  w.Key("margin");
  w.Integer(m.margin);
  w.Key("cap_hit");
  w.Bool(m.cap_hit);
  w.Key("proven");
  w.Bool(m.proven);
  w.Key("deciding_tau");
  w.Integer(m.per_tau.empty() ? 0 : m.per_tau.back().tau);
  w.Key("deciding_method");
  w.String(m.deciding_method);
  w.Key("worst_rho_at_margin_plus_1");
  w.Number(m.worst_rho_at_next);
  w.Key("worst_assignment_at_margin_plus_1");
  WriteAssignment(w, topology, m.worst_at_next);
  w.Key("automorphism_group_order");
  w.Integer(m.group_order);
  w.Key("per_tau");
  w.BeginArray();
  for (const auto& v : m.per_tau) {
    w.BeginObject();
    w.Key("tau");
    w.Integer(v.tau);
    w.Key("stable");
    w.Bool(v.stable);
    w.Key("method");
    w.String(v.method);
    w.Key("raw_assignments");
    w.Number(v.raw_assignments);
    w.Key("canonical_assignments");
    w.Number(v.canonical_assignments);
    w.Key("evaluated");
    w.Integer(v.evaluated);
    w.Key("worst_structured_rho");
    w.Number(v.worst_structured_rho);
    w.Key("worst_rho");
    w.Number(v.worst_rho);
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
}

struct Report {
  std::string config;
  skein::core::SwarmSpec spec;
  skein::core::DelayFreeReport delay_free;
  std::vector<DelayMarginResult> margins;
  skein::core::DelayMarginOptions margin_options;
  skein::core::MeanSquareScan mean_square;
  bool monte_carlo = true;
  std::vector<skein::core::LyapunovEstimate> lyapunov;
  int lyapunov_cap = 0;
  skein::core::Algorithm1Result algorithm1;
  std::vector<std::pair<std::string, double>> timings;
};

std::string Fixed(double v, int digits = 6) {
  if (!std::isfinite(v)) return "n/a";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << v;
  return os.str();
}

void PrintText(const Report& r, const Topology& topology) {
  const auto& s = r.spec;
  const auto& df = r.delay_free;
  std::cout << "skein-analyze: " << r.config << " (" << s.name << ")\n"
            << "  N = " << s.num_agents << ", |E| = " << topology.num_edges()
            << ", sigma = " << s.sigma_s << " s, K = [" << s.gains.k1 << ", " << s.gains.k2
            << "], tau_m(config) = " << s.tau_m() << "\n\n";
  std::cout << "Delay-free (Section III-A)\n"
            << "  lambda_max(L) = " << Fixed(df.lambda_max_laplacian)
            << ", Lemma 1 bound = " << Fixed(df.lemma1_bound) << "\n"
            << "  Theorem 1 as printed (s k1 < k2 < 4 k1 / (lambda_bar + 1)): "
            << (df.theorem1_printed_holds ? "holds" : "FAILS") << "\n"
            << "  corrected (s k1 < k2, k2^2 < 4 k1 / lambda for every lambda): "
            << (df.theorem1_corrected_holds ? "holds" : "fails") << "\n"
            << "  Jury region (k1 > 0, " << Fixed(df.jury_k2_interval.lo) << " < k2 < "
            << Fixed(df.jury_k2_interval.hi) << "): " << (df.jury_stable ? "stable" : "UNSTABLE")
            << "\n"
            << "  max mode spectral radius = " << Fixed(df.mode_radius.rho_max)
            << " at lambda = " << Fixed(df.mode_radius.lambda_at_max) << " ("
            << skein::core::ModeSetMethodName(df.modes.method) << ", " << df.modes.lambdas.size()
            << " lambdas)\n";
  if (df.suggestion) {
    std::cout << "  suggested gains: k1 = " << df.suggestion->gains.k1
              << ", k2 = " << df.suggestion->gains.k2 << " (max mode rho "
              << Fixed(df.suggestion->rho_max) << ", " << df.suggestion->method << ")\n";
  } else if (!df.jury_stable) {
    std::cout << "  no stable gain found\n";
  }
  std::cout
      << "\nWorst-case constant delays, every link alive (rho(Phi) < 1 for every assignment)\n";
  for (const auto& m : r.margins) {
    std::cout << "  " << std::left << std::setw(9) << skein::core::DelayClassName(m.delay_class)
              << std::right << " margin " << (m.cap_hit ? ">= " : "") << m.margin << " steps ("
              << (m.proven ? "proven exhaustively" : "stable taus partly sampled: not a proof")
              << "; ";
    if (m.cap_hit) {
      std::cout << "cap " << r.margin_options.tau_cap << " hit, worst rho at cap "
                << Fixed(m.worst_rho_at_next);
    } else {
      std::cout << "tau = " << m.margin + 1 << " unstable by " << m.deciding_method
                << ", worst rho " << Fixed(m.worst_rho_at_next) << " for "
                << Describe(topology, m.worst_at_next);
    }
    std::cout << ")\n    per tau:";
    for (const auto& v : m.per_tau) {
      std::cout << " " << v.tau << ":" << (v.stable ? "ok" : "UNSTABLE") << "/" << v.method;
    }
    std::cout << "\n";
  }
  std::cout << "\nMean-square stability, rho(T) of Q -> E[Phi Q Phi^T] (dense = exact, delays "
            << skein::core::ScanDelayLawsName(r.mean_square.laws) << " on {0..tau_m}, links "
            << r.mean_square.link_method << ")\n";
  for (const auto& m : r.mean_square.per_tau) {
    if (!m.available) continue;
    std::cout << "  tau_m = " << std::setw(2) << m.tau_m << ": rho(T) = " << Fixed(m.radius, 6)
              << "  (" << m.method << ", dim " << m.dimension
              << (m.converged ? "" : ", NOT converged") << ")\n";
  }
  std::cout << "  mean-square margin: " << (r.mean_square.cap_hit ? ">= " : "")
            << r.mean_square.margin << "\n";
  if (r.monte_carlo) {
    std::cout << "\nTop Lyapunov exponent (Monte Carlo, log growth per step, 95% CI)\n";
    for (const auto& l : r.lyapunov) {
      std::cout << "  tau_m = " << std::setw(2) << l.tau_m << ": " << std::showpos
                << Fixed(l.exponent, 6) << std::noshowpos << " +- " << Fixed(l.ci95, 6) << "  ("
                << l.runs << " runs x " << l.steps << " steps)\n";
    }
    std::cout << "\nAlgorithm 1 as printed (RANDOM: " << r.algorithm1.runs
              << " runs)\n  histogram:";
    for (const auto& [tau, count] : r.algorithm1.histogram) std::cout << " " << tau << ":" << count;
    std::cout << "\n  " << r.algorithm1.note << "\n";
  } else {
    std::cout << "\nMonte Carlo parts (Lyapunov, Algorithm 1) skipped\n";
  }
  std::cout << "\nTimings [s]:";
  for (const auto& [name, t] : r.timings) std::cout << " " << name << " " << Fixed(t, 3);
  std::cout << "\n";
}

void PrintJson(const Report& r, const Topology& topology) {
  skein::cli::JsonWriter w(std::cout);
  const auto& df = r.delay_free;
  w.BeginObject();
  w.Key("config");
  w.String(r.config);
  w.Key("name");
  w.String(r.spec.name);
  w.Key("num_agents");
  w.Integer(r.spec.num_agents);
  w.Key("num_edges");
  w.Integer(topology.num_edges());
  w.Key("sigma_s");
  w.Number(r.spec.sigma_s);
  w.Key("gains");
  w.BeginObject();
  w.Key("k1");
  w.Number(r.spec.gains.k1);
  w.Key("k2");
  w.Number(r.spec.gains.k2);
  w.EndObject();
  w.Key("tau_m_config");
  w.Integer(r.spec.tau_m());
  w.Key("theorem1_printed_holds");
  w.Bool(df.theorem1_printed_holds);
  w.Key("theorem1_corrected_holds");
  w.Bool(df.theorem1_corrected_holds);
  w.Key("theorem1_corrected_lemma1_holds");
  w.Bool(df.theorem1_corrected_lemma1_holds);
  w.Key("jury_stable");
  w.Bool(df.jury_stable);
  w.Key("jury_k2_interval");
  w.BeginArray();
  w.Number(df.jury_k2_interval.lo);
  w.Number(df.jury_k2_interval.hi);
  w.EndArray();
  w.Key("mode_spectral_radius_max");
  w.Number(df.mode_radius.rho_max);
  w.Key("mode_radius_lambda_at_max");
  w.Number(df.mode_radius.lambda_at_max);
  w.Key("mode_radius_method");
  w.String(skein::core::ModeSetMethodName(df.modes.method));
  w.Key("mode_lambda_count");
  w.Integer(static_cast<long long>(df.modes.lambdas.size()));
  w.Key("lambda_max_laplacian");
  w.Number(df.lambda_max_laplacian);
  w.Key("lemma1_bound");
  w.Number(df.lemma1_bound);
  if (!df.jury_stable) {
    w.Key("suggested_gains");
    if (df.suggestion) {
      w.BeginObject();
      w.Key("k1");
      w.Number(df.suggestion->gains.k1);
      w.Key("k2");
      w.Number(df.suggestion->gains.k2);
      w.Key("mode_spectral_radius_max");
      w.Number(df.suggestion->rho_max);
      w.Key("method");
      w.String(df.suggestion->method);
      w.EndObject();
    } else {
      w.Null();
    }
  }
  w.Key("constant_delay_margin");
  w.BeginObject();
  for (const auto& m : r.margins) {
    w.Key(skein::core::DelayClassName(m.delay_class));
    w.Integer(m.margin);
  }
  w.Key("tau_cap");
  w.Integer(r.margin_options.tau_cap);
  w.Key("exhaustive_budget");
  w.Number(r.margin_options.exhaustive_budget);
  w.Key("details");
  w.BeginObject();
  for (const auto& m : r.margins) {
    w.Key(skein::core::DelayClassName(m.delay_class));
    WriteMargin(w, topology, m);
  }
  w.EndObject();
  w.EndObject();
  w.Key("mean_square_radius");
  w.BeginArray();
  for (const auto& m : r.mean_square.per_tau) {
    if (m.available) {
      w.Number(m.radius);
    } else {
      w.Null();
    }
  }
  w.EndArray();
  w.Key("mean_square_margin");
  w.Integer(r.mean_square.margin);
  w.Key("mean_square");
  w.BeginObject();
  w.Key("cap_hit");
  w.Bool(r.mean_square.cap_hit);
  w.Key("delay_laws");
  w.String(skein::core::ScanDelayLawsName(r.mean_square.laws));
  w.Key("link_method");
  w.String(r.mean_square.link_method);
  w.Key("per_tau");
  w.BeginArray();
  for (const auto& m : r.mean_square.per_tau) {
    w.BeginObject();
    w.Key("tau_m");
    w.Integer(m.tau_m);
    w.Key("radius");
    w.Number(m.radius);
    w.Key("method");
    w.String(m.method);
    w.Key("dimension");
    w.Integer(m.dimension);
    w.Key("converged");
    w.Bool(m.converged);
    w.Key("residual");
    w.Number(m.residual);
    w.EndObject();
  }
  w.EndArray();
  w.EndObject();
  if (r.monte_carlo) {
    w.Key("lyapunov");
    w.BeginArray();
    for (const auto& l : r.lyapunov) {
      w.BeginObject();
      w.Key("tau_m");
      w.Integer(l.tau_m);
      w.Key("exponent");
      w.Number(l.exponent);
      w.Key("ci95");
      w.Number(l.ci95);
      w.Key("runs");
      w.Integer(l.runs);
      w.Key("steps");
      w.Integer(l.steps);
      w.EndObject();
    }
    w.EndArray();
    w.Key("algorithm1");
    w.BeginObject();
    w.Key("runs");
    w.Integer(r.algorithm1.runs);
    w.Key("random");
    w.Bool(true);
    w.Key("histogram");
    w.BeginObject();
    for (const auto& [tau, count] : r.algorithm1.histogram) {
      w.Key(std::to_string(tau));
      w.Integer(count);
    }
    w.EndObject();
    w.Key("cap_hits");
    w.Integer(r.algorithm1.cap_hits);
    w.Key("note");
    w.String(r.algorithm1.note);
    w.EndObject();
  } else {
    w.Key("lyapunov");
    w.Null();
    w.Key("algorithm1");
    w.Null();
  }
  w.Key("timings_s");
  w.BeginObject();
  for (const auto& [name, t] : r.timings) {
    w.Key(name);
    w.Number(t);
  }
  w.EndObject();
  w.EndObject();
}

int PositiveInt(const skein::cli::Args& args, const std::string& name, long long fallback,
                long long min_value) {
  const long long v = args.GetInt(name, fallback);
  if (v < min_value || v > 1000000000LL) {
    throw skein::cli::UsageError("option '--" + name +
                                 "' must be an integer >= " + std::to_string(min_value));
  }
  return static_cast<int>(v);
}

int Run(int argc, char** argv) {
  const std::vector<skein::cli::OptionSpec> options = {
      {"config", "scenario YAML file", true, ""},
      {"json", "write one JSON document to stdout", false, ""},
      {"lyapunov-runs", "Monte Carlo runs per tau_m for the Lyapunov exponent", true, "32"},
      {"lyapunov-steps", "steps per Lyapunov run", true, "20000"},
      {"algorithm1-runs", "runs of the paper's (random) Algorithm 1", true, "100"},
      {"tau-cap", "largest constant delay scanned", true, "8"},
      {"mean-square-cap", "largest tau_m for the mean-square and Lyapunov scans", true, "12"},
      {"exhaustive-budget", "canonical constant-delay assignments per tau before sampling", true,
       "1e5"},
      {"dense-limit", "mean square: largest reduced operator solved densely (exact)", true, "700"},
      {"keep-fixed-delays", "keep fixed delay laws in the tau_m scans (default: all uniform)",
       false, ""},
      {"seed", "seed of the Monte Carlo and sampled parts", true, "the config's seed"},
      {"skip-monte-carlo", "skip the Lyapunov exponents and Algorithm 1", false, ""},
  };
  const skein::cli::Args args(argc, argv, "skein-analyze",
                              "Stability analyses of a skein scenario: Theorem 1 (printed and "
                              "corrected), Jury, worst-case constant-delay margins, mean-square "
                              "radius, Lyapunov exponents and the paper's Algorithm 1.",
                              options);
  if (args.help_requested()) {
    std::cout << args.Usage();
    return 0;
  }
  Report r;
  r.config = args.Require("config");
  const bool json = args.Has("json");
  const int lyap_runs = PositiveInt(args, "lyapunov-runs", 32, 1);
  const int lyap_steps = PositiveInt(args, "lyapunov-steps", 20000, 1);
  const int alg1_runs = PositiveInt(args, "algorithm1-runs", 100, 0);
  const int tau_cap = PositiveInt(args, "tau-cap", 8, 0);
  const int ms_cap = PositiveInt(args, "mean-square-cap", 12, 0);
  const int dense_limit = PositiveInt(args, "dense-limit", 700, 0);
  const double budget = args.GetDouble("exhaustive-budget", 1e5);
  if (!(budget >= 0.0)) throw skein::cli::UsageError("option '--exhaustive-budget' must be >= 0");
  const auto laws = args.Has("keep-fixed-delays") ? skein::core::ScanDelayLaws::kKeepFixed
                                                  : skein::core::ScanDelayLaws::kAllUniform;
  r.monte_carlo = !args.Has("skip-monte-carlo");

  r.spec = skein::config::LoadSwarmSpec(r.config);
  const std::uint64_t seed =
      args.Has("seed") ? static_cast<std::uint64_t>(args.GetInt("seed", 1)) : r.spec.seed;
  const Topology topology(r.spec.num_agents, r.spec.edges);
  Stopwatch total, lap;

  r.delay_free = skein::core::AnalyzeDelayFree(r.spec, topology);
  r.timings.push_back({"delay_free", lap.Lap()});

  r.margin_options.tau_cap = tau_cap;
  r.margin_options.exhaustive_budget = budget;
  r.margin_options.seed = seed;
  r.margin_options.progress = Progress;
  for (const DelayClass c : kClasses) {
    r.margins.push_back(skein::core::CalcConstantDelayMargin(topology, r.spec.gains, r.spec.sigma_s,
                                                             c, r.margin_options));
  }
  r.timings.push_back({"constant_delay_margin", lap.Lap()});

  skein::core::MeanSquareOptions ms;
  ms.tau_cap = ms_cap;
  ms.dense_limit = dense_limit;
  ms.laws = laws;
  ms.progress = Progress;
  r.mean_square = skein::core::ScanMeanSquare(r.spec, topology, ms);
  r.timings.push_back({"mean_square", lap.Lap()});

  if (r.monte_carlo) {
    skein::core::LyapunovOptions lo;
    lo.runs = lyap_runs;
    lo.steps = lyap_steps;
    lo.seed = seed;
    lo.tau_cap = ms_cap;
    lo.laws = laws;
    lo.progress = Progress;
    r.lyapunov = skein::core::ScanLyapunov(r.spec, topology, lo);
    r.timings.push_back({"lyapunov", lap.Lap()});

    skein::core::Algorithm1Options ao;
    ao.runs = alg1_runs;
    ao.seed = seed;
    ao.laws = laws;
    ao.progress = Progress;
    r.algorithm1 = skein::core::RunAlgorithm1(r.spec, topology, ao);
    r.timings.push_back({"algorithm1", lap.Lap()});
  }
  r.timings.push_back({"total", total.Lap()});

  if (json) {
    PrintJson(r, topology);
  } else {
    PrintText(r, topology);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const skein::cli::UsageError& e) {
    std::cerr << "skein-analyze: " << e.what() << "\n(see skein-analyze --help)\n";
    return 2;
  } catch (const skein::config::ConfigError& e) {
    std::cerr << "skein-analyze: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "skein-analyze: invalid scenario: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "skein-analyze: error: " << e.what() << "\n";
    return 1;
  }
}

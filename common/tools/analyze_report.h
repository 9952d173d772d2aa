#pragma once
/// @file
/// skein-analyze: every stability analysis of a scenario (delay-free verdicts, worst-case constant
/// delay margins, the mean-square radius per tau_m, Monte Carlo Lyapunov exponents, the paper's
/// Algorithm 1), its command line (defaults stated once, here), and the report as text or JSON.

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skein/core/algorithm1.h"
#include "skein/core/delay_margin.h"
#include "skein/core/lyapunov.h"
#include "skein/core/mean_square.h"
#include "skein/core/stability.h"
#include "skein/core/swarm_spec.h"

namespace skein::tools {

struct AnalyzeOptions {
  std::string config_path;
  bool json = false;               ///< one JSON document on stdout instead of the text report
  int lyapunov_runs = 32;          ///< Monte Carlo runs per tau_m
  int lyapunov_steps = 20000;      ///< steps per Lyapunov run
  int algorithm1_runs = 100;       ///< runs of the paper's (random) Algorithm 1
  int tau_cap = 8;                 ///< largest constant delay scanned
  int mean_square_cap = 12;        ///< largest tau_m of the mean-square and Lyapunov scans
  double exhaustive_budget = 1e5;  ///< canonical constant-delay assignments per tau before sampling
  int dense_limit = 700;           ///< mean square: largest reduced operator solved densely
  bool keep_fixed_delays = false;  ///< keep fixed delay laws in the tau_m scans (else all uniform)
  /// Seed of the Monte Carlo and sampled parts; default: the config's.
  std::optional<std::uint64_t> seed;
  bool skip_monte_carlo = false;  ///< no Lyapunov exponents, no Algorithm 1
  /// Skip the structured fast paths (ring Fourier mean square): the general path, as reference and
  /// as the benchmark's in-run peer.
  bool general_path = false;
  int arnoldi_max_krylov = 0;  ///< mean square: Arnoldi Krylov size, 0 = automatic
};

void AddAnalyzeOptions(CLI::App& app, AnalyzeOptions* options);

/// Every result of one analysis run.
struct Report {
  std::string config;  ///< the scenario file
  core::SwarmSpec spec;
  core::DelayFreeReport delay_free;
  std::vector<core::DelayMarginResult> margins;  ///< internal, channel, both
  core::DelayMarginOptions margin_options;
  core::MeanSquareScan mean_square;
  bool monte_carlo = true;  ///< false: lyapunov and algorithm1 were skipped
  std::vector<core::LyapunovEstimate> lyapunov;
  core::Algorithm1Result algorithm1;
  std::vector<std::pair<std::string, double>> timings;  ///< wall seconds per part, then "total"
};

/// Loads options.config_path and runs every analysis, logging progress (spdlog, info).
/// @throws config::ConfigError for a bad scenario (also for one the analyses reject as invalid).
Report BuildReport(const AnalyzeOptions& options);

/// The human-readable report.
void PrintText(const Report& report, std::ostream& out);

/// The report as one JSON object. Keys (scripts read them): config, name, num_agents, num_edges,
/// sigma_s, gains {k1, k2}, tau_m_config, theorem1_printed_holds, theorem1_corrected_holds,
/// theorem1_corrected_lemma1_holds, jury_stable, jury_k2_interval [lo, hi],
/// mode_spectral_radius_max, mode_radius_lambda_at_max, mode_radius_method, mode_lambda_count,
/// lambda_max_laplacian, lemma1_bound, suggested_gains (only when not Jury-stable; null if none
/// found), constant_delay_margin {internal, channel, both, tau_cap, exhaustive_budget, details},
/// mean_square_radius [per tau_m, null if unavailable], mean_square_margin,
/// mean_square_margin_proven, mean_square {cap_hit, delay_laws, link_method, margin_proven,
/// unproven_tau [...], per_tau [{tau_m, radius, method, dimension, converged, residual, bound,
/// error_bound}]},
/// lyapunov [...] and algorithm1 {...} (null when skipped), timings_s. Non-finite numbers are null.
nlohmann::json ReportToJson(const Report& report);

/// BuildReport, then the report on `out` (JSON with --json). @returns 0.
int RunAnalyze(const AnalyzeOptions& options, std::ostream& out);

/// skein-analyze's main (the report on stdout). @returns the exit code.
int AnalyzeMain(int argc, const char* const* argv) noexcept;

}  // namespace skein::tools

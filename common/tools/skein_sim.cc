// skein-sim: the reference simulator. Loads a swarm config, runs the hybrid-delay formation
// protocol with counter-based link failures and delays, and writes CSVs and a summary.

#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "skein/cli/args.h"
#include "skein/cli/output.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/core/gain_gate.h"
#include "skein/core/simulator.h"

namespace {

constexpr int kExitUsage = 2;
constexpr int kExitUnstable = 3;

std::vector<skein::cli::OptionSpec> Options() {
  return {
      {"config", "swarm scenario YAML (see config/README.md)", true, ""},
      {"out", "directory for states.csv, links.csv and summary.json", true, ""},
      {"states-csv", "write the per-step agent states to this CSV", true, ""},
      {"links-csv", "write the per-step link states to this CSV", true, ""},
      {"json", "print the summary as JSON on stdout", false, ""},
      {"steps", "override the number of steps", true, "from config"},
      {"seed", "override the random seed", true, "from config"},
      {"compensate", "compare delayed samples with the reference at their own step", false, ""},
      {"force", "run even if the gains are not delay-free stable", false, ""},
      {"quiet", "no progress on stderr", false, ""},
  };
}

int Run(const skein::cli::Args& args) {
  namespace core = skein::core;
  core::SwarmSpec spec = skein::config::LoadSwarmSpec(args.Require("config"));
  spec.steps = args.GetInt("steps", spec.steps);
  spec.seed = static_cast<std::uint64_t>(args.GetInt("seed", static_cast<long long>(spec.seed)));
  if (args.Has("compensate")) spec.delay_compensated = true;
  if (spec.steps < 1) throw skein::cli::UsageError("--steps must be >= 1");

  const core::DelayFreeVerdict verdict = core::CheckDelayFreeStability(spec);
  if (!verdict.stable) {
    std::cerr << "skein-sim: the gains k1 = " << spec.gains.k1 << ", k2 = " << spec.gains.k2
              << " are not stable without delay: " << verdict.reason << '\n';
    if (!args.Has("force")) {
      std::cerr << "refusing to run; pass --force to run anyway\n";
      return kExitUnstable;
    }
    std::cerr << "--force given: running anyway\n";
  }

  std::optional<std::string> states_path = args.Get("states-csv");
  std::optional<std::string> links_path = args.Get("links-csv");
  std::optional<std::string> summary_path;
  if (const auto out = args.Get("out")) {
    std::filesystem::create_directories(*out);
    if (!states_path) states_path = *out + "/states.csv";
    if (!links_path) links_path = *out + "/links.csv";
    summary_path = *out + "/summary.json";
  }
  std::unique_ptr<skein::cli::StatesCsvWriter> states;
  std::unique_ptr<skein::cli::LinksCsvWriter> links;
  if (states_path)
    states = std::make_unique<skein::cli::StatesCsvWriter>(*states_path, spec.sigma_s);
  if (links_path) links = std::make_unique<skein::cli::LinksCsvWriter>(*links_path);

  const bool progress = !args.Has("quiet");
  const std::int64_t tick = std::max<std::int64_t>(1, spec.steps / 10);
  const auto t0 = std::chrono::steady_clock::now();
  const core::SimulationSummary summary = core::RunSimulation(spec, [&](const core::StepView& v) {
    if (states) states->Write(v);
    if (links) links->Write(v);
    if (progress && (v.step + 1) % tick == 0 && spec.steps >= 10000) {
      std::cerr << "skein-sim: step " << v.step + 1 << "/" << spec.steps << '\n';
    }
  });
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (summary_path) {
    std::ofstream f(*summary_path);
    skein::cli::JsonWriter w(f);
    skein::cli::WriteSummaryJson(w, summary);
  }
  if (args.Has("json")) {
    skein::cli::JsonWriter w(std::cout);
    skein::cli::WriteSummaryJson(w, summary);
  } else {
    std::cout << "scenario " << (spec.name.empty() ? args.Require("config") : spec.name)
              << ": N = " << spec.num_agents << ", sigma = " << spec.sigma_s
              << " s, tau_m = " << spec.tau_m()
              << (spec.delay_compensated ? ", delay-compensated" : "") << '\n'
              << skein::cli::FormatSummary(summary);
    if (states_path) std::cout << "states: " << *states_path << '\n';
    if (links_path) std::cout << "links: " << *links_path << '\n';
  }
  if (progress) {
    std::cerr << "skein-sim: " << spec.steps * spec.num_agents << " agent-steps in " << elapsed
              << " s\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const skein::cli::Args args(argc, argv, "skein-sim",
                                "Reference simulator of the hybrid-delay formation protocol.",
                                Options());
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    return Run(args);
  } catch (const skein::cli::UsageError& e) {
    std::cerr << "skein-sim: " << e.what() << "\n(see skein-sim --help)\n";
    return kExitUsage;
  } catch (const skein::config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << "skein-sim: " << e.what() << '\n';
    return 1;
  }
}

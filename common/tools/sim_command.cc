#include "common/tools/sim_command.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>

#include <spdlog/spdlog.h>

#include "skein/cli/app.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/core/gain_gate.h"
#include "skein/core/simulator.h"

namespace skein::tools {

void AddSimOptions(CLI::App& app, SimOptions* o) {
  cli::AddConfigOption(app, &o->config_path)->required();
  app.add_option("--out", o->out_dir, "directory for states.csv, links.csv and summary.json");
  app.add_option("--states-csv", o->states_csv, "write the per-step agent states to this CSV");
  app.add_option("--links-csv", o->links_csv, "write the per-step link states to this CSV");
  app.add_flag("--json", o->json, "print the summary as JSON on stdout");
  app.add_option("--steps", o->steps, "override the number of steps (default: the config's)")
      ->check(cli::Positive());
  app.add_option("--seed", o->seed, "override the random seed (default: the config's)");
  app.add_flag("--compensate", o->compensate,
               "compare delayed samples with the reference at their own step");
  app.add_flag("--force", o->force,
               "skip the delay-free gain check (run even if the gains are unstable)");
  app.add_flag("--quiet", o->quiet, "no progress on stderr");
}

int RunSim(const SimOptions& o, std::ostream& out) {
  core::SwarmSpec spec = config::LoadSwarmSpec(o.config_path);
  if (o.steps) config::OverrideSteps(*o.steps, "--steps", &spec);
  if (o.seed) spec.seed = *o.seed;
  if (o.compensate) spec.delay_compensated = true;

  if (o.force) {
    spdlog::warn("--force given: the delay-free gain check is skipped");
  } else if (const core::DelayFreeVerdict verdict = core::CheckDelayFreeStability(spec);
             !verdict.stable) {
    spdlog::error("the gains k1 = {}, k2 = {} are not {}stable without delay: {}", spec.gains.k1,
                  spec.gains.k2, verdict.undecided ? "proven " : "", verdict.reason);
    spdlog::error("refusing to run; pass --force to run anyway");
    return cli::kExitUnstable;
  }

  std::string states_path = o.states_csv;
  std::string links_path = o.links_csv;
  std::string summary_path;
  if (!o.out_dir.empty()) {
    std::filesystem::create_directories(o.out_dir);
    if (states_path.empty()) states_path = o.out_dir + "/states.csv";
    if (links_path.empty()) links_path = o.out_dir + "/links.csv";
    summary_path = o.out_dir + "/summary.json";
  }
  std::unique_ptr<cli::StatesCsvWriter> states;
  std::unique_ptr<cli::LinksCsvWriter> links;
  if (!states_path.empty())
    states = std::make_unique<cli::StatesCsvWriter>(states_path, spec.sigma_s);
  if (!links_path.empty()) links = std::make_unique<cli::LinksCsvWriter>(links_path);

  const bool progress = !o.quiet && spec.steps >= 10000;
  const std::int64_t tick = std::max<std::int64_t>(1, spec.steps / 10);
  const auto t0 = std::chrono::steady_clock::now();
  const core::SimulationSummary summary = core::RunSimulation(spec, [&](const core::StepView& v) {
    if (states) states->Write(v);
    if (links) links->Write(v);
    if (progress && (v.step + 1) % tick == 0) spdlog::info("step {}/{}", v.step + 1, spec.steps);
  });
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const nlohmann::json summary_json = cli::SummaryToJson(summary);
  if (!summary_path.empty()) cli::WriteJsonFile(summary_path, summary_json);
  if (o.json) {
    out << summary_json.dump() << '\n';
  } else {
    out << "scenario " << (spec.name.empty() ? o.config_path : spec.name)
        << ": N = " << spec.num_agents << ", sigma = " << spec.sigma_s
        << " s, tau_m = " << spec.tau_m() << (spec.delay_compensated ? ", delay-compensated" : "")
        << '\n'
        << cli::FormatSummary(summary);
    if (!states_path.empty()) out << "states: " << states_path << '\n';
    if (!links_path.empty()) out << "links: " << links_path << '\n';
  }
  if (!o.quiet) {
    spdlog::info("{} agent-steps in {:.6g} s", spec.steps * spec.num_agents, elapsed);
  }
  return cli::kExitOk;
}

int SimMain(int argc, const char* const* argv) noexcept {
  return cli::RunMain<SimOptions>(
      argc, argv, "skein-sim", "Reference simulator of the hybrid-delay formation protocol.",
      AddSimOptions, [](const SimOptions& o) { return RunSim(o, std::cout); });
}

}  // namespace skein::tools

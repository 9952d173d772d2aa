// skein-sim's command line and run: the options, the gain gate's exit code, the summary JSON and
// the files --out writes.

#include "common/tools/sim_command.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "skein/cli/app.h"
#include "skein/cli/log.h"
#include "skein/config/load.h"
#include "skein/core/simulator.h"

namespace skein::tools {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kPaperScenarioFile = SKEIN_CONFIG_DIR "/paper_switching_tau2.yaml";

class SimCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    cli::InitLogging("skein_tools_tests", cli::LogLevel::warn);
    dir_ = fs::temp_directory_path() /
           ("skein_tools_tests_sim_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Parses `args` (after the program name) into options_.
  void Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "skein-sim");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    app_.parse(static_cast<int>(argv.size()), argv.data());
  }
  json RunJson() {
    std::ostringstream out;
    EXPECT_EQ(RunSim(options_, out), cli::kExitOk);
    return json::parse(out.str());
  }

  CLI::App app_{"test", "skein-sim"};
  SimOptions options_;
  fs::path dir_;

 private:
  bool added_ = (AddSimOptions(app_, &options_), true);
};

TEST_F(SimCommandTest, JsonSummaryEqualsTheSimulatorsSummary) {
  Parse({"--config", kPaperScenarioFile, "--json"});
  const json j = RunJson();
  const core::SimulationSummary s =
      core::RunSimulation(config::LoadSwarmSpec(kPaperScenarioFile), {});
  EXPECT_EQ(j["steps"], 2000);  // the config's
  EXPECT_EQ(j["num_agents"], 4);
  EXPECT_EQ(j["tail_start_step"], s.tail_start_step);
  EXPECT_EQ(j["rms_error_tail_m"].get<double>(), s.rms_error_tail_m);  // round-trips exactly
  EXPECT_EQ(j["max_error_tail_m"].get<double>(), s.max_error_tail_m);
  EXPECT_EQ(j["max_error_m"].get<double>(), s.max_error_m);
  EXPECT_EQ(j["final_rms_error_m"].get<double>(), s.final_rms_error_m);
  EXPECT_EQ(j["tail_growth_per_step"].get<double>(), s.tail_growth_per_step);
  EXPECT_EQ(j["diverged"], false);
  EXPECT_EQ(j["divergence_step"], -1);
  EXPECT_EQ(j["links_alive_fraction"].get<double>(), s.links_alive_fraction);
  // README: tail RMS error 0.165 m at tau_m = 2.
  EXPECT_NEAR(j["rms_error_tail_m"].get<double>(), 0.165, 5e-4);
}

TEST_F(SimCommandTest, OverridesStepsSeedAndCompensation) {
  Parse(
      {"--config", kPaperScenarioFile, "--json", "--steps", "300", "--seed", "5", "--compensate"});
  EXPECT_EQ(options_.steps, 300);
  EXPECT_EQ(options_.seed, 5u);
  EXPECT_TRUE(options_.compensate);
  const json j = RunJson();
  core::SwarmSpec spec = config::LoadSwarmSpec(kPaperScenarioFile);
  spec.steps = 300;
  spec.seed = 5;
  spec.delay_compensated = true;
  const core::SimulationSummary s = core::RunSimulation(spec, {});
  EXPECT_EQ(j["steps"], 300);
  EXPECT_EQ(j["rms_error_tail_m"].get<double>(), s.rms_error_tail_m);
  EXPECT_EQ(j["links_alive_fraction"].get<double>(), s.links_alive_fraction);
}

TEST_F(SimCommandTest, OutWritesTheCsvsAndTheSummary) {
  Parse({"--config", kPaperScenarioFile, "--steps", "10", "--out", dir_.string(), "--quiet"});
  std::ostringstream out;
  ASSERT_EQ(RunSim(options_, out), cli::kExitOk);
  EXPECT_NE(out.str().find("scenario paper_switching_tau2: N = 4, sigma = 0.2 s, tau_m = 2"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("states: " + (dir_ / "states.csv").string()), std::string::npos);
  std::ifstream summary(dir_ / "summary.json");
  const json j = json::parse(summary);
  EXPECT_EQ(j["steps"], 10);
  std::ifstream states(dir_ / "states.csv");
  std::string header;
  std::getline(states, header);
  EXPECT_EQ(header.rfind("step,t_s,agent,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(states, line);) ++rows;
  EXPECT_EQ(rows, 10 * 4);
  std::ifstream links(dir_ / "links.csv");
  std::getline(links, header);
  EXPECT_EQ(header, "step,i,j,alive,delay_ij,delay_ji");
}

TEST_F(SimCommandTest, UnstableGainsExit3UnlessForced) {
  std::ifstream in(kPaperScenarioFile);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("k2: 0.13"), 8, "k2: 3.0");
  fs::create_directories(dir_);
  const std::string path = (dir_ / "unstable.yaml").string();
  std::ofstream(path) << text;
  Parse({"--config", path, "--json", "--steps", "50"});
  std::ostringstream out;
  EXPECT_EQ(RunSim(options_, out), cli::kExitUnstable);
  EXPECT_TRUE(out.str().empty());
  options_.force = true;
  EXPECT_EQ(RunSim(options_, out), cli::kExitOk);
  EXPECT_EQ(json::parse(out.str())["steps"], 50);
}

TEST_F(SimCommandTest, ForceSkipsTheGainCheckEntirely) {
  // Unstable gains on the 4096-ring: without --force the gate logs its verdict and refuses; with
  // --force nothing of the check runs, so its verdict is never logged (the log is captured).
  std::ifstream in(SKEIN_CONFIG_DIR "/scale_ring_4096.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("k2: 0.13"), 8, "k2: 3.0");
  fs::create_directories(dir_);
  const std::string path = (dir_ / "unstable_4096.yaml").string();
  std::ofstream(path) << text;
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "capture", std::make_shared<spdlog::sinks::ostream_sink_st>(log)));
  Parse({"--config", path, "--json", "--steps", "5", "--quiet"});
  std::ostringstream out;
  const int refused = RunSim(options_, out);
  const std::string refused_log = log.str();
  log.str("");
  options_.force = true;
  const int forced = RunSim(options_, out);
  const std::string forced_log = log.str();
  spdlog::set_default_logger(previous);
  EXPECT_EQ(refused, cli::kExitUnstable);
  EXPECT_NE(refused_log.find("not stable without delay"), std::string::npos) << refused_log;
  EXPECT_EQ(forced, cli::kExitOk);
  EXPECT_EQ(forced_log.find("stable"), std::string::npos) << forced_log;
  EXPECT_NE(forced_log.find("gain check is skipped"), std::string::npos) << forced_log;
  EXPECT_EQ(json::parse(out.str())["steps"], 5);
}

TEST_F(SimCommandTest, StepsMustBePositiveAndConfigIsRequired) {
  EXPECT_THROW(Parse({"--config", kPaperScenarioFile, "--steps", "0"}), CLI::ValidationError);
  CLI::App app{"test", "skein-sim"};
  SimOptions o;
  AddSimOptions(app, &o);
  const char* argv[] = {"skein-sim", "--json"};
  EXPECT_THROW(app.parse(2, argv), CLI::RequiredError);
}

TEST(SimRunMainTest, ExitCodes) {
  const auto run = [](std::vector<const char*> argv) {
    CLI::App app{"test", "skein-sim"};
    SimOptions o;
    AddSimOptions(app, &o);
    std::ostringstream out;
    return cli::RunMain(app, static_cast<int>(argv.size()), argv.data(),
                        [&] { return RunSim(o, out); });
  };
  EXPECT_EQ(run({"skein-sim", "--help"}), cli::kExitOk);
  EXPECT_EQ(run({"skein-sim", "--config", kPaperScenarioFile.c_str(), "--steps", "0"}),
            cli::kExitUsage);
  EXPECT_EQ(run({"skein-sim", "--config", SKEIN_CONFIG_DIR "/../tests/data/bad_sigma.yaml"}),
            cli::kExitUsage);
  EXPECT_EQ(run({"skein-sim", "--config", kPaperScenarioFile.c_str(), "--steps", "20", "--quiet"}),
            cli::kExitOk);
}

}  // namespace
}  // namespace skein::tools

// skein-analyze's report: the JSON keys the scripts read (tests/bench/swarm_scale_bench.py,
// bench/run_benchmarks.sh, the ctest cli.* tests), with values checked against closed forms for
// the paper's 4-ring and the figures the README gives for config/paper_switching_tau2.yaml.

#include "common/tools/analyze_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "skein/cli/app.h"
#include "skein/cli/log.h"
#include "skein/config/load.h"

namespace skein::tools {
namespace {

using nlohmann::json;

const std::string kPaperConfig = SKEIN_CONFIG_DIR "/paper_switching_tau2.yaml";

class AnalyzeReportTest : public ::testing::Test {
 protected:
  void SetUp() override { cli::InitLogging("skein_tools_tests", cli::LogLevel::warn); }
};

// What a script sees: the document as printed by skein-analyze --json, parsed again.
json AnalyzeAsScript(const AnalyzeOptions& options) {
  std::ostringstream out;
  EXPECT_EQ(RunAnalyze(options, out), cli::kExitOk);
  return json::parse(out.str());
}

std::string TempPath(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return (std::filesystem::temp_directory_path() /
          ("skein_tools_tests_" + std::string(info->name()) + "_" + name))
      .string();
}

// The paper config with k2 replaced: a Jury-unstable scenario.
std::string WriteUnstableConfig() {
  std::ifstream in(kPaperConfig);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("k2: 0.13");
  EXPECT_NE(at, std::string::npos);
  text.replace(at, 8, "k2: 3.0");
  const std::string path = TempPath("unstable.yaml");
  std::ofstream(path) << text;
  return path;
}

TEST_F(AnalyzeReportTest, PaperConfigWithoutMonteCarloHasTheScriptsKeysAndTheClosedForms) {
  AnalyzeOptions o;
  o.config_path = kPaperConfig;
  o.json = true;
  o.skip_monte_carlo = true;
  const json j = AnalyzeAsScript(o);

  for (const char* key : {"config",
                          "name",
                          "num_agents",
                          "num_edges",
                          "sigma_s",
                          "gains",
                          "tau_m_config",
                          "theorem1_printed_holds",
                          "theorem1_corrected_holds",
                          "theorem1_corrected_lemma1_holds",
                          "jury_stable",
                          "jury_k2_interval",
                          "mode_spectral_radius_max",
                          "mode_radius_lambda_at_max",
                          "mode_radius_method",
                          "mode_lambda_count",
                          "lambda_max_laplacian",
                          "lemma1_bound",
                          "constant_delay_margin",
                          "mean_square_radius",
                          "mean_square_margin",
                          "mean_square",
                          "lyapunov",
                          "algorithm1",
                          "timings_s"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_FALSE(j.contains("suggested_gains")) << "only written for Jury-unstable gains";

  EXPECT_EQ(j["config"], kPaperConfig);
  EXPECT_EQ(j["name"], "paper_switching_tau2");
  EXPECT_EQ(j["num_agents"], 4);
  EXPECT_EQ(j["num_edges"], 4);
  EXPECT_EQ(j["tau_m_config"], 2);
  const double sigma = j["sigma_s"], k1 = j["gains"]["k1"], k2 = j["gains"]["k2"];
  EXPECT_EQ(sigma, 0.2);
  EXPECT_EQ(k1, 0.08);
  EXPECT_EQ(k2, 0.13);

  // The 4-ring's Laplacian spectrum is 2 - 2 cos(2 pi k / 4) = {0, 2, 2, 4}: lambda_max(L) = 4, and
  // the modes are eigenvalues of I + L, so lambda_top = 5. The Jury interval is
  // sigma k1 < k2 < 2 / (sigma lambda_top) + sigma k1 / 2 = (0.016, 2.008).
  const double lambda_max = 2.0 - 2.0 * std::cos(std::numbers::pi);
  EXPECT_NEAR(j["lambda_max_laplacian"].get<double>(), lambda_max, 1e-12);
  const double lambda_top = 1.0 + lambda_max;
  ASSERT_TRUE(j["jury_k2_interval"].is_array());
  ASSERT_EQ(j["jury_k2_interval"].size(), 2u);
  EXPECT_NEAR(j["jury_k2_interval"][0].get<double>(), sigma * k1, 1e-15);
  EXPECT_NEAR(j["jury_k2_interval"][1].get<double>(), 2.0 / (sigma * lambda_top) + sigma * k1 / 2,
              1e-12);
  EXPECT_NEAR(j["jury_k2_interval"][1].get<double>(), 2.008, 1e-12);
  EXPECT_EQ(j["jury_stable"], true);

  // Theorem 1 as printed needs k2 < 4 k1 / (lambda_bar + 1) = 0.064 with the Lemma 1 bound
  // lambda_bar = 4 (every degree and mean neighbour degree is 2): it fails. The corrected condition
  // k2^2 < 4 k1 / lambda_top = 0.064 holds (0.0169).
  EXPECT_NEAR(j["lemma1_bound"].get<double>(), 4.0, 1e-12);
  EXPECT_EQ(j["theorem1_printed_holds"], false);
  EXPECT_EQ(j["theorem1_corrected_holds"], true);
  EXPECT_EQ(j["theorem1_corrected_lemma1_holds"], true);

  // Every lambda in [1, 5] gives complex roots (k2^2 < 4 k1 / lambda), |z|^2 = 1 - sigma lambda
  // (k2 - sigma k1), largest at lambda = 1 (the subgraph with no link alive): 0.98853 (README).
  const double rho_closed_form = std::sqrt(1.0 - sigma * (k2 - sigma * k1));
  EXPECT_NEAR(j["mode_spectral_radius_max"].get<double>(), rho_closed_form, 1e-12);
  EXPECT_NEAR(j["mode_spectral_radius_max"].get<double>(), 0.98853, 5e-6);
  EXPECT_NEAR(j["mode_radius_lambda_at_max"].get<double>(), 1.0, 1e-12);
  EXPECT_EQ(j["mode_radius_method"], "exhaustive_subgraphs");  // 2^4 subgraphs

  // README: internal margin 2 (all internal delays 3 gives rho = 1.00447), channel >= 8 (cap),
  // both 2.
  const json& margin = j["constant_delay_margin"];
  EXPECT_EQ(margin["internal"], 2);
  EXPECT_EQ(margin["channel"], 8);
  EXPECT_EQ(margin["both"], 2);
  EXPECT_EQ(margin["tau_cap"], 8);
  EXPECT_EQ(margin["exhaustive_budget"].get<double>(), 1e5);
  const json& internal = margin["details"]["internal"];
  EXPECT_EQ(internal["margin"], 2);
  EXPECT_EQ(internal["cap_hit"], false);
  EXPECT_EQ(internal["proven"], true);
  EXPECT_EQ(internal["deciding_tau"], 3);
  EXPECT_NEAR(internal["worst_rho_at_margin_plus_1"].get<double>(), 1.00447, 5e-6);
  EXPECT_EQ(internal["worst_assignment_at_margin_plus_1"]["internal"], json::parse("[3, 3, 3, 3]"));
  EXPECT_EQ(internal["automorphism_group_order"], 8);  // the dihedral group of the square
  EXPECT_EQ(internal["per_tau"].size(), 4u);           // tau = 0..3
  EXPECT_EQ(margin["details"]["channel"]["cap_hit"], true);
  // Channel assignments: 2|E| = 8 directed channels, from/to 1-based over the base edges.
  const json& channels =
      margin["details"]["channel"]["worst_assignment_at_margin_plus_1"]["channel"];
  ASSERT_EQ(channels.size(), 8u);
  EXPECT_EQ(channels[0]["from"], 1);
  EXPECT_EQ(channels[0]["to"], 2);
  EXPECT_EQ(channels[1]["from"], 2);
  EXPECT_EQ(channels[1]["to"], 1);

  // README: mean-square radius 0.9772 at tau_m = 0 ... 1.0068 at tau_m = 12, margin 11.
  const json& ms = j["mean_square_radius"];
  ASSERT_EQ(ms.size(), 13u);
  EXPECT_NEAR(ms[0].get<double>(), 0.9772, 5e-5);
  EXPECT_NEAR(ms[12].get<double>(), 1.0068, 5e-5);
  EXPECT_EQ(j["mean_square_margin"], 11);
  EXPECT_EQ(j["mean_square"]["cap_hit"], false);
  EXPECT_EQ(j["mean_square"]["delay_laws"], "all_uniform");
  EXPECT_EQ(j["mean_square"]["link_method"], "bernoulli");
  EXPECT_EQ(j["mean_square"]["per_tau"].size(), 13u);

  EXPECT_TRUE(j["lyapunov"].is_null());
  EXPECT_TRUE(j["algorithm1"].is_null());
  for (const char* part : {"delay_free", "constant_delay_margin", "mean_square", "total"}) {
    EXPECT_TRUE(j["timings_s"][part].is_number()) << part;
  }
  EXPECT_FALSE(j["timings_s"].contains("lyapunov"));
}

TEST_F(AnalyzeReportTest, MonteCarloPartsAreObjectsWhenRun) {
  AnalyzeOptions o;
  o.config_path = kPaperConfig;
  o.tau_cap = 0;
  o.mean_square_cap = 1;
  o.lyapunov_runs = 2;
  o.lyapunov_steps = 200;
  o.algorithm1_runs = 5;
  const json j = ReportToJson(BuildReport(o));
  ASSERT_TRUE(j["lyapunov"].is_array());
  ASSERT_EQ(j["lyapunov"].size(), 2u);  // tau_m = 0, 1
  EXPECT_EQ(j["lyapunov"][1]["tau_m"], 1);
  EXPECT_EQ(j["lyapunov"][1]["runs"], 2);
  EXPECT_EQ(j["lyapunov"][1]["steps"], 200);
  EXPECT_LT(j["lyapunov"][1]["exponent"].get<double>(), 0.0);
  ASSERT_TRUE(j["algorithm1"].is_object());
  EXPECT_EQ(j["algorithm1"]["runs"], 5);
  EXPECT_EQ(j["algorithm1"]["random"], true);
  int total = 0;
  for (const auto& [tau, count] : j["algorithm1"]["histogram"].items()) total += count.get<int>();
  EXPECT_EQ(total, 5);
  EXPECT_TRUE(j["timings_s"]["lyapunov"].is_number());
  EXPECT_TRUE(j["timings_s"]["algorithm1"].is_number());
}

TEST_F(AnalyzeReportTest, UnstableGainsGetASuggestionInsideTheJuryInterval) {
  AnalyzeOptions o;
  o.config_path = WriteUnstableConfig();
  o.skip_monte_carlo = true;
  o.tau_cap = 1;
  o.mean_square_cap = 1;
  const json j = ReportToJson(BuildReport(o));
  EXPECT_EQ(j["jury_stable"], false);
  // k2 = 3: the lambda = 5 mode has real roots; the larger |z| is
  // |1 - s l k2 / 2 - sqrt((s l k2)^2 / 4 - s^2 l k1)| = 1.99466 (the gain gate's message).
  const double s = 0.2, l = 5.0, k1 = 0.08, k2 = 3.0;
  const double rho =
      std::abs(1 - s * l * k2 / 2 - std::sqrt(s * s * l * l * k2 * k2 / 4 - s * s * l * k1));
  EXPECT_NEAR(j["mode_spectral_radius_max"].get<double>(), rho, 1e-12);
  EXPECT_NEAR(j["mode_radius_lambda_at_max"].get<double>(), 5.0, 1e-12);
  ASSERT_TRUE(j["suggested_gains"].is_object());
  EXPECT_EQ(j["suggested_gains"]["k1"], 0.08);  // k1 kept, k2 searched
  EXPECT_GT(j["suggested_gains"]["k2"].get<double>(), 0.016);
  EXPECT_LT(j["suggested_gains"]["k2"].get<double>(), 2.008);
  EXPECT_LT(j["suggested_gains"]["mode_spectral_radius_max"].get<double>(), 1.0);
  EXPECT_EQ(j["suggested_gains"]["method"], "k2_line_search");
  EXPECT_EQ(j["constant_delay_margin"]["internal"], -1);  // unstable without any delay
  std::filesystem::remove(o.config_path);
}

TEST_F(AnalyzeReportTest, NonFiniteNumbersAreNull) {
  Report r;
  r.config = "x.yaml";
  r.spec.num_agents = 1;
  r.delay_free.mode_radius.rho_max = std::nan("");
  r.mean_square.per_tau.resize(2);
  r.mean_square.per_tau[0].available = false;
  r.mean_square.per_tau[0].radius = std::nan("");
  r.mean_square.per_tau[1].radius = HUGE_VAL;
  const json j = json::parse(ReportToJson(r).dump());
  EXPECT_TRUE(j["mode_spectral_radius_max"].is_null());
  EXPECT_TRUE(j["mean_square_radius"][0].is_null());  // unavailable
  EXPECT_TRUE(j["mean_square_radius"][1].is_null());  // infinite
  EXPECT_TRUE(j["mean_square"]["per_tau"][0]["radius"].is_null());
}

TEST_F(AnalyzeReportTest, TextReportNamesEveryPart) {
  AnalyzeOptions o;
  o.config_path = kPaperConfig;
  o.skip_monte_carlo = true;
  o.tau_cap = 3;
  o.mean_square_cap = 2;
  std::ostringstream out;
  PrintText(BuildReport(o), out);
  const std::string text = out.str();
  for (const char* part : {"Delay-free (Section III-A)", "Theorem 1 as printed", "FAILS",
                           "Jury region (k1 > 0, 0.016000 < k2 < 2.008000): stable",
                           "max mode spectral radius = 0.988534 at lambda = 1.000000",
                           "internal  margin 2 steps", "tau = 3 unstable by", "internal [3 3 3 3]",
                           "channel   margin >= 3 steps", "mean-square margin: >= 2",
                           "Monte Carlo parts (Lyapunov, Algorithm 1) skipped", "Timings [s]:"}) {
    EXPECT_NE(text.find(part), std::string::npos) << part << "\n" << text;
  }
}

TEST_F(AnalyzeReportTest, UnconvergedArnoldiMakesTheMarginUnproven) {
  // Forced not to converge: the general path, Arnoldi from dimension 1, a 2-vector Krylov space.
  AnalyzeOptions o;
  o.config_path = kPaperConfig;
  o.skip_monte_carlo = true;
  o.tau_cap = 0;
  o.mean_square_cap = 2;
  o.general_path = true;
  o.dense_limit = 0;
  o.arnoldi_max_krylov = 2;
  o.json = true;
  const json j = AnalyzeAsScript(o);
  EXPECT_EQ(j["mean_square_margin_proven"], false);
  EXPECT_EQ(j["mean_square"]["margin_proven"], false);
  EXPECT_FALSE(j["mean_square"]["unproven_tau"].empty());
  bool any_unconverged = false;
  for (const json& t : j["mean_square"]["per_tau"]) {
    EXPECT_EQ(t["method"], "arnoldi");
    EXPECT_EQ(t["bound"], "residual");
    any_unconverged = any_unconverged || !t["converged"].get<bool>();
  }
  EXPECT_TRUE(any_unconverged);
  std::ostringstream out;
  PrintText(BuildReport(o), out);
  EXPECT_NE(out.str().find("UNPROVEN (not established at tau_m ="), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("NOT converged"), std::string::npos) << out.str();
  // The default (ring Fourier) path on the same scenario: a proven margin and brackets.
  AnalyzeOptions d;
  d.config_path = kPaperConfig;
  d.skip_monte_carlo = true;
  d.tau_cap = 0;
  d.mean_square_cap = 2;
  d.json = true;
  const json k = AnalyzeAsScript(d);
  EXPECT_EQ(k["mean_square_margin_proven"], true);
  EXPECT_TRUE(k["mean_square"]["unproven_tau"].empty());
  for (const json& t : k["mean_square"]["per_tau"]) {
    EXPECT_EQ(t["method"], "ring_fourier");
    EXPECT_EQ(t["bound"], "bracket");
    EXPECT_LT(t["error_bound"].get<double>(), 1e-11);
  }
}

std::vector<std::string> Words(const std::string& text) {
  std::istringstream in(text);
  return {std::istream_iterator<std::string>(in), std::istream_iterator<std::string>()};
}

// The command line: defaults stated once (the struct), range checks by CLI11.
class AnalyzeOptionsTest : public ::testing::Test {
 protected:
  void Parse(std::vector<std::string> args) {
    args.insert(args.begin(), "skein-analyze");
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    app.parse(static_cast<int>(argv.size()), argv.data());
  }
  CLI::App app{"test", "skein-analyze"};
  AnalyzeOptions o;
  void SetUp() override { AddAnalyzeOptions(app, &o); }
};

TEST_F(AnalyzeOptionsTest, Defaults) {
  Parse({"--config", "a.yaml"});
  EXPECT_EQ(o.config_path, "a.yaml");
  EXPECT_EQ(o.lyapunov_runs, 32);
  EXPECT_EQ(o.lyapunov_steps, 20000);
  EXPECT_EQ(o.algorithm1_runs, 100);
  EXPECT_EQ(o.tau_cap, 8);
  EXPECT_EQ(o.mean_square_cap, 12);
  EXPECT_EQ(o.exhaustive_budget, 1e5);
  EXPECT_EQ(o.dense_limit, 700);
  EXPECT_FALSE(o.seed.has_value());
  EXPECT_FALSE(o.json || o.keep_fixed_delays || o.skip_monte_carlo);
  // --help shows the defaults from the struct.
  const std::string help = app.help();
  const std::string line = help.substr(help.find("--lyapunov-runs"));
  EXPECT_NE(line.substr(0, line.find('\n')).find("=32"), std::string::npos) << help;
}

TEST_F(AnalyzeOptionsTest, Values) {
  Parse(
      Words("--config a.yaml --json --lyapunov-runs 8 --lyapunov-steps 2000 --algorithm1-runs 0 "
            "--tau-cap 0 --mean-square-cap 0 --exhaustive-budget 2e6 --dense-limit 0 "
            "--keep-fixed-delays --seed 7 --skip-monte-carlo --general-path "
            "--arnoldi-max-krylov 5"));
  EXPECT_TRUE(o.json && o.keep_fixed_delays && o.skip_monte_carlo && o.general_path);
  EXPECT_EQ(o.arnoldi_max_krylov, 5);
  EXPECT_EQ(o.lyapunov_runs, 8);
  EXPECT_EQ(o.lyapunov_steps, 2000);
  EXPECT_EQ(o.algorithm1_runs, 0);
  EXPECT_EQ(o.tau_cap, 0);
  EXPECT_EQ(o.mean_square_cap, 0);
  EXPECT_EQ(o.exhaustive_budget, 2e6);
  EXPECT_EQ(o.dense_limit, 0);
  EXPECT_EQ(o.seed, 7u);
}

TEST_F(AnalyzeOptionsTest, RangeChecks) {
  for (const auto& bad :
       {"--lyapunov-runs 0", "--lyapunov-steps 0", "--algorithm1-runs -1", "--tau-cap -1",
        "--mean-square-cap 2000000000", "--dense-limit x", "--exhaustive-budget -1",
        "--exhaustive-budget nan", "--exhaustive-budget lots", "--seed x"}) {
    CLI::App app2{"test", "skein-analyze"};
    AnalyzeOptions o2;
    AddAnalyzeOptions(app2, &o2);
    const std::vector<std::string> words =
        Words(std::string("skein-analyze --config a.yaml ") + bad);
    std::vector<const char*> argv;
    for (const auto& w : words) argv.push_back(w.c_str());
    EXPECT_THROW(app2.parse(static_cast<int>(argv.size()), argv.data()), CLI::ParseError) << bad;
  }
}

TEST_F(AnalyzeOptionsTest, ConfigIsRequired) { EXPECT_THROW(Parse({}), CLI::RequiredError); }

TEST(AnalyzeRunMainTest, ExitCodes) {
  const auto run = [](std::vector<const char*> argv) {
    CLI::App app{"test", "skein-analyze"};
    AnalyzeOptions o;
    AddAnalyzeOptions(app, &o);
    std::ostringstream out;
    return cli::RunMain(app, static_cast<int>(argv.size()), argv.data(),
                        [&] { return RunAnalyze(o, out); });
  };
  EXPECT_EQ(run({"skein-analyze", "--help"}), cli::kExitOk);
  EXPECT_EQ(run({"skein-analyze"}), cli::kExitUsage);
  EXPECT_EQ(run({"skein-analyze", "--config", kPaperConfig.c_str(), "--tau-cap", "-1"}),
            cli::kExitUsage);
  EXPECT_EQ(run({"skein-analyze", "--config", SKEIN_CONFIG_DIR "/no_such_file.yaml"}),
            cli::kExitUsage);
}

}  // namespace
}  // namespace skein::tools

// skein-analyze: every stability analysis of a scenario file, as a human-readable report or JSON.
// Delay-free verdicts (Theorem 1 printed/corrected, Jury, mode radii), worst-case constant-delay
// margins, the exact mean-square radius per tau_m, Monte Carlo Lyapunov exponents and the paper's
// (randomised) Algorithm 1.

#include <iostream>

#include "common/tools/analyze_report.h"
#include "skein/cli/app.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Stability analyses of a skein scenario: Theorem 1 (printed and corrected), Jury, worst-case "
      "constant-delay margins, mean-square radius, Lyapunov exponents and the paper's Algorithm 1.",
      "skein-analyze"};
  skein::tools::AnalyzeOptions options;
  skein::tools::AddAnalyzeOptions(app, &options);
  return skein::cli::RunMain(app, argc, argv,
                             [&] { return skein::tools::RunAnalyze(options, std::cout); });
}

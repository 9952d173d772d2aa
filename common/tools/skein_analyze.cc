// skein-analyze: every stability analysis of a scenario file, as a human-readable report or JSON.
// Delay-free verdicts (Theorem 1 printed/corrected, Jury, mode radii), worst-case constant-delay
// margins, the exact mean-square radius per tau_m, Monte Carlo Lyapunov exponents and the paper's
// (randomised) Algorithm 1.

#include "common/tools/analyze_report.h"

int main(int argc, char** argv) { return skein::tools::AnalyzeMain(argc, argv); }

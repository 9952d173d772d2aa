// Reproduces the paper's Section IV results against independent derivations.

#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/config/load.h"
#include "skein/core/simulator.h"

namespace skein::core {
namespace {

TEST(PaperReproductionTest, ConsistentFormationConvergesWithoutDelay) {
  // Fixed topology and switching topology (p = 0.7): the error decays geometrically; the slowest
  // mode (lambda = 1) has |z| = sqrt(1 - sigma (k2 - sigma k1)) = 0.98853, so 3000 steps take an
  // initial error of ~10 m far below 1e-6.
  for (const double p : {1.0, 0.7}) {
    const SwarmSpec spec = testing::PaperSpec(p);
    double final_max = 0.0;
    const SimulationSummary s = RunSimulation(spec, [&](const StepView& v) {
      if (v.step != spec.steps - 1) return;
      for (std::size_t i = 0; i < v.states.size(); ++i) {
        for (int a = 0; a < 3; ++a) {
          final_max = std::max(final_max, std::abs(v.states[i].pos[a] - v.refs[i].pos[a]));
        }
      }
    });
    EXPECT_FALSE(s.diverged);
    EXPECT_GT(s.max_error_m, 1.0) << "the run must start away from the formation";
    EXPECT_LT(final_max, 1e-6) << "p = " << p;
    EXPECT_LT(s.rms_error_tail_m, 1e-6) << "p = " << p;
  }
}

// Steady error of the printed (backward-difference) circle on the fixed 4-ring, derived here:
// with delta = xi - f, the position error obeys delta_x(t+1) = delta_x + sigma delta_v + c(t) with
// c(t) = -(P(t+1) - 2 P(t) + P(t-1)) = 4 sin^2(w/2) P(t). The agents' phases (0, pi/2, pi, 3pi/2)
// form the k = 1 Fourier mode of the ring, an eigenvector of I + L with lambda = 1 + 2 - 2cos(pi/2)
// = 3. In steady state each agent's planar error is a rotating vector of constant length
//   A = 4 sin^2(w/2) R |H(e^{jw})|,  H(z) = (z - 1 + s lambda k2) / ((z-1)(z-1+s lambda k2) + s^2
//   lambda k1).
double PrintedCircleSteadyError(double sigma, double k1, double k2, double radius, double w) {
  const double lambda = 3.0;
  const std::complex<double> z = std::polar(1.0, w);
  const std::complex<double> num = z - 1.0 + sigma * lambda * k2;
  const std::complex<double> den =
      (z - 1.0) * (z - 1.0 + sigma * lambda * k2) + sigma * sigma * lambda * k1;
  return 4.0 * std::pow(std::sin(w / 2), 2) * radius * std::abs(num / den);
}

TEST(PaperReproductionTest, PrintedFormationLeavesTheDerivedSteadyError) {
  SwarmSpec spec = testing::PaperSpec(1.0);
  spec.formation.kind = FormationSpec::Kind::kCirclePrinted;
  const double want = PrintedCircleSteadyError(0.2, 0.08, 0.13, 1.0, std::numbers::pi / 24);
  ASSERT_GT(want, 1e-3);  // a visible error (0.224 m for the paper's settings)
  double lo = 1e9, hi = 0.0;
  const SimulationSummary s = RunSimulation(spec, [&](const StepView& v) {
    if (v.step < 2500) return;
    for (std::size_t i = 0; i < v.states.size(); ++i) {
      const double e =
          std::hypot(v.states[i].pos[0] - v.refs[i].pos[0], v.states[i].pos[1] - v.refs[i].pos[1]);
      lo = std::min(lo, e);
      hi = std::max(hi, e);
    }
  });
  EXPECT_NEAR(lo, want, 1e-9 + 1e-6 * want);
  EXPECT_NEAR(hi, want, 1e-9 + 1e-6 * want);
  EXPECT_NEAR(s.rms_error_tail_m, want, 1e-6 * want);
  // The consistent circle has no such error.
  spec.formation.kind = FormationSpec::Kind::kCircleConsistent;
  EXPECT_LT(RunSimulation(spec).rms_error_tail_m, 1e-6);
}

struct DeploymentCase {
  std::string file;
  std::vector<Vec3> targets;  // the paper's O_i
};

class DeploymentTest : public ::testing::TestWithParam<int> {};

TEST_P(DeploymentTest, AgentsEndWithinAMillimetreOfTheTargets) {
  const int tau_m = GetParam();
  const std::vector<DeploymentCase> cases = {
      {"paper_deployment_case1.yaml", {{10, 0, 0}, {25, 8.66, 0}, {25, -8.66, 0}, {0, 0, 0}}},
      {"paper_deployment_case2.yaml",
       {{25, 8.66, 0}, {20.5278, 10.8961, 0}, {25, -8.66, 0}, {20.5278, -10.8961, 0}}},
  };
  for (const DeploymentCase& c : cases) {
    SwarmSpec spec = config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/" + c.file);
    spec.delays.t_m_s = tau_m * spec.sigma_s;
    ASSERT_EQ(spec.tau_m(), tau_m);
    Simulator sim(spec);
    for (std::int64_t t = 0; t < spec.steps; ++t) sim.Step();
    for (int i = 0; i < 4; ++i) {
      const Vec3& p = sim.states()[i].pos;
      const double d =
          std::hypot(p[0] - c.targets[i][0], p[1] - c.targets[i][1], p[2] - c.targets[i][2]);
      // The paper prints targets to 4 decimals (2.2361 for sqrt(5)); allow that rounding too.
      EXPECT_LT(d, 1e-3) << c.file << " agent " << i + 1 << " tau_m " << tau_m;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(TauUpTo2, DeploymentTest, ::testing::Values(0, 1, 2));

}  // namespace
}  // namespace skein::core

// A direct simulation of Eq. 12 must agree with the Phi recursion of Eq. 19 for the same draws.

#include "skein/core/error_system.h"

#include <vector>

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/core/simulator.h"

namespace skein::core {
namespace {

// Stacked one-axis error [delta(t); ...; delta(t - tau_m)] taken from recorded simulator states.
Eigen::VectorXd Stack(const std::vector<Eigen::VectorXd>& deltas, std::int64_t t, int tau_m) {
  const auto block = deltas[0].size();
  Eigen::VectorXd x(block * (tau_m + 1));
  for (int l = 0; l <= tau_m; ++l) x.segment(block * l, block) = deltas[t - l];
  return x;
}

struct Recording {
  std::vector<Eigen::VectorXd> delta_x;  // per step, [dx_0, dv_0, dx_1, dv_1, ...] along x
  std::vector<NetworkRealization> network;
};

Recording Record(const SwarmSpec& spec) {
  Recording rec;
  RunSimulation(spec, [&](const StepView& v) {
    Eigen::VectorXd d(2 * v.states.size());
    for (std::size_t i = 0; i < v.states.size(); ++i) {
      d(2 * i) = v.states[i].pos[0] - v.refs[i].pos[0];
      d(2 * i + 1) = v.states[i].vel[0] - v.refs[i].vel[0];
    }
    rec.delta_x.push_back(d);
    rec.network.push_back(*v.network);
  });
  return rec;
}

void ExpectPhiRecursionMatches(const SwarmSpec& spec) {
  const Recording rec = Record(spec);
  const Topology topo(spec.num_agents, spec.edges);
  const int tau_m = spec.tau_m();
  // One-step agreement at every step, and a 400-step product from t0 = tau_m.
  const std::int64_t t0 = tau_m;
  Eigen::VectorXd x = Stack(rec.delta_x, t0, tau_m);
  double max_one_step = 0.0, max_product = 0.0;
  for (std::int64_t t = t0; t + 1 < static_cast<std::int64_t>(rec.delta_x.size()) && t < t0 + 400;
       ++t) {
    const Eigen::MatrixXd phi =
        CalcErrorSystemMatrix(topo, spec.gains, spec.sigma_s, tau_m, rec.network[t]);
    const Eigen::VectorXd want = Stack(rec.delta_x, t + 1, tau_m);
    max_one_step =
        std::max(max_one_step, (phi * Stack(rec.delta_x, t, tau_m) - want).cwiseAbs().maxCoeff());
    x = phi * x;
    max_product = std::max(max_product, (x - want).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(max_one_step, 1e-12);
  EXPECT_LT(max_product, 1e-9);
  // The error must not be trivially zero, or the comparison would prove nothing.
  EXPECT_GT(rec.delta_x[t0].norm(), 0.1);
}

TEST(ErrorSystemTest, DelayCompensatedMovingFormationFollowsPhi) {
  SwarmSpec spec = testing::PaperSpec(0.7, 0.4);  // switching topology, tau_m = 2
  spec.delay_compensated = true;
  ASSERT_EQ(spec.tau_m(), 2);
  ExpectPhiRecursionMatches(spec);
}

TEST(ErrorSystemTest, PrintedProtocolFollowsPhiForAStaticFormation) {
  // With f constant, r(t) = r(t - tau), so Eq. 12 as printed is exactly the Phi recursion.
  SwarmSpec spec = testing::PaperSpec(0.7, 0.6);  // tau_m = 3
  spec.formation.kind = FormationSpec::Kind::kOffsets;
  spec.formation.offsets = {{1, 0, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}};
  ASSERT_EQ(spec.tau_m(), 3);
  ExpectPhiRecursionMatches(spec);
}

TEST(ErrorSystemTest, PrintedProtocolWithMovingFormationDoesNot) {
  // Given a moving formation and delays, Eq. 12 as printed compares xi(t - tau) with f(t): the
  // error gets a forcing term, and the homogeneous Phi recursion must NOT reproduce it.
  SwarmSpec spec = testing::PaperSpec(0.7, 0.4);
  const Recording rec = Record(spec);
  const Topology topo(spec.num_agents, spec.edges);
  double worst = 0.0;
  for (std::int64_t t = 2; t < 200; ++t) {
    const Eigen::MatrixXd phi =
        CalcErrorSystemMatrix(topo, spec.gains, spec.sigma_s, 2, rec.network[t]);
    worst = std::max(worst, (phi * Stack(rec.delta_x, t, 2) - Stack(rec.delta_x, t + 1, 2)).norm());
  }
  EXPECT_GT(worst, 1e-3);
}

TEST(ErrorSystemTest, NoDelayPhiIsTheKroneckerForm) {
  // tau_m = 0, all links alive: Phi = I (x) A~ - (I + L) (x) sigma B K (Eq. 6).
  const SwarmSpec spec = testing::PaperSpec();
  const Topology topo(4, spec.edges);
  NetworkRealization r;
  r.link_alive = {1, 1, 1, 1};
  r.internal_delay = {0, 0, 0, 0};
  r.channel_delay.assign(8, 0);
  const Eigen::MatrixXd phi = CalcErrorSystemMatrix(topo, spec.gains, 0.2, 0, r);
  Eigen::Matrix2d a;
  a << 1, 0.2, 0, 1;
  Eigen::Matrix2d bk;
  bk << 0, 0, 0.2 * 0.08, 0.2 * 0.13;
  Eigen::MatrixXd il = topo.CalcLaplacian() + Eigen::MatrixXd::Identity(4, 4);
  Eigen::MatrixXd want(8, 8);
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      want.block<2, 2>(2 * i, 2 * j) =
          (i == j ? a : Eigen::Matrix2d::Zero().eval()) - il(i, j) * bk;
    }
  }
  EXPECT_LT((phi - want).cwiseAbs().maxCoeff(), 1e-15);
}

}  // namespace
}  // namespace skein::core

// The second-moment operator against a brute-force E[Phi Q Phi^T] over every outcome, against a
// Monte Carlo estimate of the growth of E||delta||^2, and against the delay-free closed form.

#include "skein/core/mean_square.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "paper_spec.h"
#include "skein/core/error_system.h"
#include "skein/core/lyapunov.h"
#include "skein/core/random.h"
#include "skein/core/stability.h"

namespace skein::core {
namespace {

Eigen::MatrixXd RandomSymmetric(int n, std::uint64_t seed) {
  Eigen::MatrixXd q(n, n);
  const StepKey key = MakeStepKey(seed, 0);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      q(a, b) = q(b, a) =
          ToUnit(Draw(key, DrawStream::kMonteCarlo, static_cast<std::uint64_t>(a * n + b))) - 0.5;
    }
  }
  return q;
}

// Enumerates every (link alive, internal delay, channel delay) outcome with its probability, for
// Bernoulli links with survival p and the delay laws of `delays`.
template <typename F>
void ForEachOutcome(const Topology& t, const DelayModel& delays, double p, const F& f) {
  const int ne = t.num_edges(), n = t.num_agents(), nc = 2 * ne, tm = delays.tau_m();
  const int vars = n + nc;
  long long total = 1LL << ne;
  for (int v = 0; v < vars; ++v) total *= tm + 1;
  NetworkRealization r;
  r.link_alive.resize(ne);
  r.internal_delay.resize(n);
  r.channel_delay.resize(nc);
  for (long long code = 0; code < total; ++code) {
    long long c = code;
    double prob = 1.0;
    for (int e = 0; e < ne; ++e, c >>= 1) {
      r.link_alive[e] = c & 1;
      prob *= (c & 1) ? p : 1.0 - p;
    }
    for (int i = 0; i < n; ++i, c /= tm + 1) {
      r.internal_delay[i] = static_cast<int>(c % (tm + 1));
      prob *= delays.Probability(delays.internal_law(i), r.internal_delay[i]);
    }
    for (int k = 0; k < nc; ++k, c /= tm + 1) {
      r.channel_delay[k] = static_cast<int>(c % (tm + 1));
      prob *= delays.Probability(delays.channel_law(k), r.channel_delay[k]);
    }
    if (prob > 0.0) f(r, prob);
  }
}

// Psi = H Phi G for the reduced state y = [x(t+1); x(t); ...; x(t - tau)]: G lifts y to the
// consistent full state (v(t-l) = (x(t-l+1) - x(t-l)) / sigma) and H reads y back.
Eigen::MatrixXd ReducedFromFull(const Eigen::MatrixXd& phi, int n, int tau, double s) {
  const int nf = 2 * n * (tau + 1), nr = n * (tau + 2);
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(nf, nr), h = Eigen::MatrixXd::Zero(nr, nf);
  for (int l = 0; l <= tau; ++l) {
    for (int j = 0; j < n; ++j) {
      g(2 * n * l + 2 * j, n * (l + 1) + j) = 1.0;  // x_j(t - l)
      g(2 * n * l + 2 * j + 1, n * l + j) = 1.0 / s;
      g(2 * n * l + 2 * j + 1, n * (l + 1) + j) = -1.0 / s;
      h(n * (l + 1) + j, 2 * n * l + 2 * j) = 1.0;
    }
  }
  for (int j = 0; j < n; ++j) {  // x_j(t + 1) = x_j(t) + sigma v_j(t)
    h(j, 2 * j) = 1.0;
    h(j, 2 * j + 1) = s;
  }
  return h * phi * g;
}

void ExpectOperatorMatchesBruteForce(const SwarmSpec& spec, const Topology& t) {
  const int tm = spec.tau_m();
  const DelayModel delays(spec.delays, t, tm);
  const MeanSquareOperator op(t, spec.gains, spec.sigma_s, tm, delays,
                              std::vector<double>(t.num_edges(), spec.link.p));
  const int n = op.state_dim();
  ASSERT_EQ(n, 2 * t.num_agents() * (tm + 1));
  // E[Phi (x) Phi] acts on vec(Q) as vec(E[Phi Q Phi^T]).
  Eigen::MatrixXd kron = Eigen::MatrixXd::Zero(n * n, n * n);
  Eigen::MatrixXd mean = Eigen::MatrixXd::Zero(n, n);
  double total = 0.0;
  ForEachOutcome(t, delays, spec.link.p, [&](const NetworkRealization& r, double prob) {
    const Eigen::MatrixXd phi = CalcErrorSystemMatrix(t, spec.gains, spec.sigma_s, tm, r);
    total += prob;
    mean += prob * phi;
    for (int a = 0; a < n; ++a) {
      for (int b = 0; b < n; ++b) {
        if (phi(a, b) != 0.0) kron.block(a * n, b * n, n, n) += prob * phi(a, b) * phi;
      }
    }
  });
  EXPECT_NEAR(total, 1.0, 1e-12);
  EXPECT_LT((op.Mean() - mean).cwiseAbs().maxCoeff(), 1e-13);
  for (int k = 0; k < 3; ++k) {
    // vec(Phi Q Phi^T) = (Phi (x) Phi) vec(Q) (column-major vec).
    const Eigen::MatrixXd q = RandomSymmetric(n, 10 + k);
    const Eigen::VectorXd vq = Eigen::Map<const Eigen::VectorXd>(q.data(), n * n);
    const Eigen::VectorXd vt = kron * vq;
    const Eigen::MatrixXd want = Eigen::Map<const Eigen::MatrixXd>(vt.data(), n, n);
    EXPECT_LT((op.Apply(q) - want).cwiseAbs().maxCoeff(), 1e-13);
  }
  // The reduced (consistent-state) operator against E[Psi Q Psi^T] with Psi = H Phi G.
  const MeanSquareOperator red(t, spec.gains, spec.sigma_s, tm, delays,
                               std::vector<double>(t.num_edges(), spec.link.p),
                               MeanSquareOperator::Representation::kReduced);
  const int nr = red.state_dim();
  ASSERT_EQ(nr, t.num_agents() * (tm + 2));
  const Eigen::MatrixXd qr = RandomSymmetric(nr, 99);
  Eigen::MatrixXd want_r = Eigen::MatrixXd::Zero(nr, nr), mean_r = Eigen::MatrixXd::Zero(nr, nr);
  ForEachOutcome(t, delays, spec.link.p, [&](const NetworkRealization& r, double prob) {
    const Eigen::MatrixXd psi =
        ReducedFromFull(CalcErrorSystemMatrix(t, spec.gains, spec.sigma_s, tm, r), t.num_agents(),
                        tm, spec.sigma_s);
    want_r += prob * psi * qr * psi.transpose();
    mean_r += prob * psi;
  });
  EXPECT_LT((red.Apply(qr) - want_r).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((red.Mean() - mean_r).cwiseAbs().maxCoeff(), 1e-12);
  // The spectral radius of E[Phi (x) Phi] (on all of R^{n x n}) equals rho(T) on symmetric Q.
  const double rho_kron = kron.eigenvalues().cwiseAbs().maxCoeff();
  MeanSquareOptions full;
  full.reduce = false;
  EXPECT_NEAR(CalcMeanSquareRadius(spec, t, full).radius, rho_kron, 1e-9);
  EXPECT_NEAR(CalcMeanSquareRadius(spec, t).radius, rho_kron, 1e-9);
}

TEST(MeanSquareTest, OperatorMatchesBruteForceTwoAgentsOneLink) {
  SwarmSpec spec = testing::PaperSpec(0.6, 0.2);  // tau_m = 1, all delays uniform on {0, 1}
  spec.num_agents = 2;
  spec.edges = {{0, 1}};
  spec.gains = {0.5, 0.4};  // stiffer, so the terms are not tiny
  ExpectOperatorMatchesBruteForce(spec, Topology(2, spec.edges));
}

TEST(MeanSquareTest, OperatorMatchesBruteForceSharedAgentAndMixedLaws) {
  // A 3-path: agent 1's degree d_1 = w_01 + w_12 couples both links; agent 0's internal delay is
  // fixed at 1 and channel 2 -> 1 fixed at 0, the rest uniform on {0, 1}.
  SwarmSpec spec = testing::PaperSpec(0.7, 0.2);
  spec.num_agents = 3;
  spec.edges = {{0, 1}, {1, 2}};
  spec.gains = {0.4, 0.3};
  spec.delays.internal_per_agent = {DelaySpec{DelaySpec::Kind::kFixed, 1}, std::nullopt,
                                    std::nullopt};
  spec.delays.channel_per_link = {{2, 1, DelaySpec{DelaySpec::Kind::kFixed, 0}}};
  ExpectOperatorMatchesBruteForce(spec, Topology(3, spec.edges));
}

TEST(MeanSquareTest, ReductionsAgreeWithFullDenseOperator) {
  // Full operator, dense on every symmetric matrix vs reduced + automorphisms (+ Arnoldi).
  const SwarmSpec base = testing::PaperSpec(0.7);
  const Topology ring(base.num_agents, base.edges);
  for (int tau = 0; tau <= 3; ++tau) {
    const SwarmSpec s = MakeDelayScanSpec(base, tau, ScanDelayLaws::kAllUniform);
    MeanSquareOptions full;
    full.reduce = false;
    full.dense_limit = 1000;
    const MeanSquareRadius a = CalcMeanSquareRadius(s, ring, full);
    EXPECT_EQ(a.method, "dense");
    EXPECT_EQ(a.group_order, 1);
    MeanSquareOptions general;  // the general reduced + automorphism path, not ring_fourier
    general.use_structure = false;
    const MeanSquareRadius b = CalcMeanSquareRadius(s, ring, general);
    EXPECT_EQ(b.method, "dense");
    EXPECT_EQ(b.representation, "reduced");
    EXPECT_EQ(b.group_order, 8);
    EXPECT_NEAR(a.radius, b.radius, 1e-10) << tau;
    MeanSquareOptions arnoldi;
    arnoldi.dense_limit = 0;
    arnoldi.use_structure = false;
    const MeanSquareRadius c = CalcMeanSquareRadius(s, ring, arnoldi);
    EXPECT_EQ(c.method, "arnoldi");
    EXPECT_TRUE(c.converged);
    EXPECT_NEAR(c.radius, a.radius, 1e-8) << tau;
  }
}

TEST(MeanSquareTest, PerfectLinksNoDelayIsSquaredModeRadius) {
  // p = 1, tau_m = 0: Phi is deterministic, T = Phi (x) Phi, rho(T) = max over modes rho(M)^2.
  for (const Gains g : {Gains{0.08, 0.13}, Gains{0.3, 0.9}, Gains{0.02, 0.6}}) {
    SwarmSpec spec = testing::PaperSpec(1.0);
    spec.gains = g;
    const Topology ring(spec.num_agents, spec.edges);
    double want = 0.0;
    for (const double l : {1.0, 3.0, 5.0}) {  // eig(I + L) of the 4-ring
      want = std::max(want, std::pow(CalcModeSpectralRadius(g, spec.sigma_s, l), 2));
    }
    EXPECT_NEAR(CalcMeanSquareRadius(spec, ring).radius, want, 1e-10);
    MeanSquareOptions full;
    full.reduce = false;
    EXPECT_NEAR(CalcMeanSquareRadius(spec, ring, full).radius, want, 1e-10);
  }
}

TEST(MeanSquareTest, DegenerateGilbertElliottEqualsBernoulli) {
  // p_good = p_bad: the Markov-jump operator must reduce to the Bernoulli one.
  SwarmSpec spec = testing::PaperSpec(0.7, 0.2);
  const Topology ring(spec.num_agents, spec.edges);
  const double bernoulli = CalcMeanSquareRadius(spec, ring).radius;
  spec.link.kind = LinkModelSpec::Kind::kGilbertElliott;
  spec.link.p_good = spec.link.p_bad = 0.7;
  spec.link.good_to_bad = 0.2;
  spec.link.bad_to_good = 0.3;
  const MeanSquareRadius ge = CalcMeanSquareRadius(spec, ring);
  EXPECT_TRUE(ge.available);
  EXPECT_NEAR(ge.radius, bernoulli, 1e-8);
  MeanSquareOptions small;
  small.gilbert_elliott_max_edges = 2;
  EXPECT_FALSE(CalcMeanSquareRadius(spec, ring, small).available);
  EXPECT_EQ(ScanMeanSquare(spec, ring, small).link_method, "not_available");
  EXPECT_FALSE(ScanMeanSquare(spec, ring, small).margin_proven);  // no radius, no proof
}

TEST(MeanSquareTest, ApplyErrorSystemMatchesMatrix) {
  const SwarmSpec spec = MakeDelayScanSpec(testing::PaperSpec(0.7), 3, ScanDelayLaws::kAllUniform);
  const Topology ring(spec.num_agents, spec.edges);
  NetworkProcess net(spec, ring, 5);
  NetworkRealization r;
  for (int t = 0; t < 20; ++t) {
    net.Draw(t, &r);
    const Eigen::MatrixXd phi = CalcErrorSystemMatrix(ring, spec.gains, spec.sigma_s, 3, r);
    const Eigen::MatrixXd x = RandomSymmetric(static_cast<int>(phi.rows()), 70 + t).leftCols(5);
    Eigen::MatrixXd y;
    ApplyErrorSystem(ring, spec.gains, spec.sigma_s, 3, r, x, &y);
    EXPECT_LT((y - phi * x).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// The per-step growth of E||delta(t)||^2, averaged over seeded runs from isotropic unit vectors,
// by a least-squares fit of log E||delta||^2 over [t0, t1].
double MonteCarloGrowth(const SwarmSpec& spec, const Topology& t, int runs, int t0, int t1) {
  const int tm = spec.tau_m();
  const int n = 2 * t.num_agents() * (tm + 1);
  std::vector<double> mean_sq(t1 + 1, 0.0);
  NetworkRealization r;
  Eigen::MatrixXd x(n, 1), y(n, 1);
  for (int run = 0; run < runs; ++run) {
    const std::uint64_t seed = Draw(MakeStepKey(424242, tm), DrawStream::kMonteCarlo, run);
    NetworkProcess net(spec, t, seed);
    x.col(0) = RandomUnitVector(n, seed);
    for (int step = 1; step <= t1; ++step) {
      net.Draw(step - 1, &r);
      ApplyErrorSystem(t, spec.gains, spec.sigma_s, tm, r, x, &y);
      x.swap(y);
      mean_sq[step] += x.squaredNorm() / runs;
    }
  }
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const int m = t1 - t0 + 1;
  for (int step = t0; step <= t1; ++step) {
    const double ly = std::log(mean_sq[step]);
    sx += step, sy += ly, sxx += double(step) * step, sxy += step * ly;
  }
  return std::exp((m * sxy - sx * sy) / (m * sxx - sx * sx));
}

TEST(MeanSquareTest, RadiusMatchesMonteCarloSecondMomentGrowth) {
  const SwarmSpec base = testing::PaperSpec(0.7);
  const Topology ring(base.num_agents, base.edges);
  for (const int tau : {0, 2}) {
    const SwarmSpec s = MakeDelayScanSpec(base, tau, ScanDelayLaws::kAllUniform);
    const double rho = CalcMeanSquareRadius(s, ring).radius;
    const double mc = MonteCarloGrowth(s, ring, 4000, 150, 700);
    // Compare the decay rates -log(rho) (about 0.02 per step here) within 5%.
    EXPECT_NEAR(std::log(mc), std::log(rho), 0.05 * std::abs(std::log(rho))) << "tau_m " << tau;
  }
}

TEST(MeanSquareTest, ScanStopsAtFirstUnstableTau) {
  // Stiff gains that lose mean-square stability within a few steps of random delay.
  SwarmSpec spec = testing::PaperSpec(0.7);
  spec.gains = {0.6, 0.5};
  const Topology ring(spec.num_agents, spec.edges);
  MeanSquareOptions o;
  o.tau_cap = 10;
  const MeanSquareScan scan = ScanMeanSquare(spec, ring, o);
  ASSERT_FALSE(scan.cap_hit);
  ASSERT_EQ(static_cast<int>(scan.per_tau.size()), scan.margin + 2);
  for (int k = 0; k <= scan.margin; ++k) EXPECT_LT(scan.per_tau[k].radius, 1.0);
  EXPECT_GE(scan.per_tau.back().radius, 1.0);
  EXPECT_EQ(scan.link_method, "bernoulli");
}

}  // namespace
}  // namespace skein::core

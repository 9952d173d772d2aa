// Constant-delay spectral radii and margins, checked against independent constructions: the
// scalar characteristic polynomial of a single agent, the full Phi of Eq. 14 (error_system.h), and
// brute-force loops over every assignment without any symmetry reduction.

#include "skein/core/delay_margin.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "graphs.h"
#include "paper_spec.h"
#include "skein/core/error_system.h"
#include "skein/core/random.h"

namespace skein::core {
namespace {

using Poly = std::vector<double>;  // ascending coefficients

Poly Mul(const Poly& a, const Poly& b) {
  Poly c(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    for (std::size_t j = 0; j < b.size(); ++j) c[i + j] += a[i] * b[j];
  }
  return c;
}

Poly Add(Poly a, const Poly& b) {
  if (a.size() < b.size()) a.resize(b.size(), 0.0);
  for (std::size_t i = 0; i < b.size(); ++i) a[i] += b[i];
  return a;
}

Poly Monomial(int k, double c = 1.0) {
  Poly p(k + 1, 0.0);
  p[k] = c;
  return p;
}

// Largest root modulus from the companion matrix of a monic polynomial.
double RootRadius(const Poly& p) {
  const int d = static_cast<int>(p.size()) - 1;
  Eigen::MatrixXd c = Eigen::MatrixXd::Zero(d, d);
  for (int k = 0; k < d; ++k) c(0, k) = -p[d - 1 - k] / p[d];
  for (int k = 1; k < d; ++k) c(k, k - 1) = 1.0;
  return c.eigenvalues().cwiseAbs().maxCoeff();
}

// A single agent, no links, internal delay tau:
// det(z^{tau+1} I - z^tau A~ + sigma B K)
//   = (z^{tau+1} - z^tau)(z^{tau+1} - z^tau + sigma k2) + sigma^2 k1 z^tau.
Poly SingleAgentPoly(const Gains& g, double s, int tau) {
  const Poly a = Add(Monomial(tau + 1), Monomial(tau, -1.0));  // z^{tau+1} - z^tau
  return Add(Mul(a, Add(a, Monomial(0, s * g.k2))), Monomial(tau, s * s * g.k1));
}

double FullPhiRadius(const Topology& topo, const Gains& g, double s, const ConstantDelays& d) {
  NetworkRealization r;
  r.link_alive.assign(topo.num_edges(), 1);
  r.internal_delay = d.internal;
  r.channel_delay = d.channel;
  return CalcErrorSystemMatrix(topo, g, s, d.MaxDelay(), r).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(DelayMarginTest, SingleAgentMatchesScalarCharacteristicPolynomial) {
  const Topology alone(1, {});
  for (const Gains g : {Gains{0.08, 0.13}, Gains{0.5, 0.4}, Gains{0.02, 0.9}}) {
    for (int tau = 0; tau <= 7; ++tau) {
      ConstantDelays d = ConstantDelays::Zero(alone);
      d.internal[0] = tau;
      const double want = RootRadius(SingleAgentPoly(g, 0.2, tau));
      EXPECT_NEAR(CalcConstantDelaySpectralRadius(alone, g, 0.2, d), want, 1e-9) << tau;
      EXPECT_NEAR(FullPhiRadius(alone, g, 0.2, d), want, 1e-9) << tau;
      // The library's characteristic polynomial is z^0 times the same polynomial divided by z^tau
      // (the reduced state drops the zero roots).
      const Eigen::VectorXd c = CalcConstantDelayCharPoly(alone, g, 0.2, d);
      const Poly p = SingleAgentPoly(g, 0.2, tau);
      ASSERT_EQ(c.size(), static_cast<Eigen::Index>(p.size()) - tau);
      for (Eigen::Index k = 0; k < c.size(); ++k) EXPECT_NEAR(c[k], p[k + tau], 1e-12);
    }
  }
}

TEST(DelayMarginTest, SingleAgentInternalMarginMatchesPolynomialScan) {
  const Topology alone(1, {});
  for (const Gains g : {Gains{0.08, 0.13}, Gains{0.5, 0.4}, Gains{0.3, 0.25}}) {
    int want = -1;
    for (int tau = 0; tau <= 12 && RootRadius(SingleAgentPoly(g, 0.2, tau)) < 1.0; ++tau)
      want = tau;
    DelayMarginOptions o;
    o.tau_cap = 12;
    const DelayMarginResult r = CalcConstantDelayMargin(alone, g, 0.2, DelayClass::kInternal, o);
    EXPECT_EQ(r.margin, want);
    EXPECT_EQ(r.cap_hit, want == 12);
    if (!r.cap_hit) {
      EXPECT_NEAR(r.worst_rho_at_next, RootRadius(SingleAgentPoly(g, 0.2, want + 1)), 1e-9);
    }
  }
}

ConstantDelays RandomDelays(const Topology& t, int tau, std::uint64_t seed, bool internal,
                            bool channel) {
  ConstantDelays d = ConstantDelays::Zero(t);
  const StepKey key = MakeStepKey(seed, 0);
  for (int i = 0; i < t.num_agents() && internal; ++i) {
    d.internal[i] = ToIndex(Draw(key, DrawStream::kMonteCarlo, i), tau + 1);
  }
  for (int c = 0; c < 2 * t.num_edges() && channel; ++c) {
    d.channel[c] = ToIndex(Draw(key, DrawStream::kMonteCarlo, 100 + c), tau + 1);
  }
  return d;
}

TEST(DelayMarginTest, ReducedCompanionMatchesFullPhi) {
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  const Topology irregular(5, {{0, 1}, {0, 2}, {0, 3}, {3, 4}, {1, 2}});
  for (const Topology* t : {&ring, &irregular}) {
    for (int k = 0; k < 40; ++k) {
      const ConstantDelays d = RandomDelays(*t, 1 + k % 5, 1000 + k, k % 3 != 1, k % 3 != 0);
      EXPECT_NEAR(CalcConstantDelaySpectralRadius(*t, spec.gains, spec.sigma_s, d),
                  FullPhiRadius(*t, spec.gains, spec.sigma_s, d), 1e-9);
    }
  }
}

TEST(DelayMarginTest, PerModeAndCompactPathsMatchFullPhi) {
  // Uniform assignments on regular graphs take the per-mode path (rings N = 3..10, the complete
  // K5, a 3-regular prism), the others the compact companion; all against the full Phi of Eq. 14.
  const SwarmSpec spec = testing::PaperSpec();
  std::vector<Topology> graphs;
  for (int n = 3; n <= 10; ++n) graphs.push_back(testing::RingTopology(n));
  graphs.emplace_back(
      5, std::vector<Edge>{
             {0, 1}, {0, 2}, {0, 3}, {0, 4}, {1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}});
  graphs.emplace_back(
      6, std::vector<Edge>{{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}, {0, 3}, {1, 4}, {2, 5}});
  graphs.emplace_back(5, std::vector<Edge>{{0, 1}, {0, 2}, {0, 3}, {3, 4}, {1, 2}});
  for (const Topology& t : graphs) {
    for (int a = 0; a <= 3; ++a) {
      for (int b = 0; b <= 3; ++b) {
        ConstantDelays d = ConstantDelays::Zero(t);
        std::fill(d.internal.begin(), d.internal.end(), a);
        std::fill(d.channel.begin(), d.channel.end(), b);
        EXPECT_NEAR(CalcConstantDelaySpectralRadius(t, spec.gains, spec.sigma_s, d),
                    FullPhiRadius(t, spec.gains, spec.sigma_s, d), 1e-9)
            << t.num_agents() << " " << a << " " << b;
        d.internal[0] = a + 2;  // one agent delayed more: the compact path
        d.channel[1] = b + 1;
        EXPECT_NEAR(CalcConstantDelaySpectralRadius(t, spec.gains, spec.sigma_s, d),
                    FullPhiRadius(t, spec.gains, spec.sigma_s, d), 1e-9)
            << t.num_agents() << " " << a << " " << b;
      }
    }
  }
}

TEST(DelayMarginTest, CharPolyRootsAreCompanionEigenvalues) {
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  for (int k = 0; k < 20; ++k) {
    const ConstantDelays d = RandomDelays(ring, 1 + k % 6, 2000 + k, true, true);
    const Eigen::VectorXd c = CalcConstantDelayCharPoly(ring, spec.gains, spec.sigma_s, d);
    const Eigen::MatrixXd f = CalcReducedCompanionMatrix(ring, spec.gains, spec.sigma_s, d);
    ASSERT_EQ(c.size(), f.rows() + 1);
    // p(z) = det(z I - F) at a few test points, relative to |p|.
    for (const std::complex<double> z :
         {std::complex<double>(0.3, 0.8), {1.1, -0.2}, {-0.9, 0.1}}) {
      std::complex<double> p = 0.0, zk = 1.0;
      for (Eigen::Index m = 0; m < c.size(); ++m, zk *= z) p += c[m] * zk;
      const Eigen::MatrixXcd a =
          z * Eigen::MatrixXcd::Identity(f.rows(), f.cols()) - f.cast<std::complex<double>>();
      const std::complex<double> det = a.determinant();
      EXPECT_LT(std::abs(p - det), 1e-8 * std::max(1.0, std::abs(det)));
    }
  }
}

TEST(DelayMarginTest, SchurCohnKnownPolynomials) {
  // (z - 0.5)(z + 0.9) = z^2 + 0.4 z - 0.45.
  EXPECT_TRUE(IsSchurStable(Eigen::Vector3d(-0.45, 0.4, 1.0)));
  EXPECT_FALSE(IsSchurStable(Eigen::Vector3d(-0.45, 0.4, 1.0), 0.85));
  EXPECT_TRUE(IsSchurStable(Eigen::Vector3d(-0.45, 0.4, 1.0), 0.95));
  // (z - 1.1)(z - 0.1).
  EXPECT_FALSE(IsSchurStable(Eigen::Vector3d(0.11, -1.2, 1.0)));
  // A complex pair of modulus 0.99 and a root at -0.2: (z^2 - 1.6 z + 0.9801)(z + 0.2).
  const Eigen::Vector4d c(0.19602, 0.9801 - 0.32, 0.2 - 1.6, 1.0);
  EXPECT_TRUE(IsSchurStable(c));
  EXPECT_TRUE(IsSchurStable(c, 0.9901));
  EXPECT_FALSE(IsSchurStable(c, 0.9899));
}

TEST(DelayMarginTest, SchurCertificateAgreesWithEigenvalues) {
  // The margin search certifies rho < r by a Schur–Cohn test at r (1 - 1e-4); check that the
  // test on the computed polynomial separates rho (1 -+ 1e-4) for many assignments, against the
  // eigenvalues of the full Phi.
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  for (int k = 0; k < 300; ++k) {
    const int tau = k % 9;
    const ConstantDelays d = RandomDelays(ring, tau, 5000 + k, k % 3 != 1, k % 3 != 0);
    const double rho = FullPhiRadius(ring, spec.gains, spec.sigma_s, d);
    const Eigen::VectorXd c = CalcConstantDelayCharPoly(ring, spec.gains, spec.sigma_s, d);
    EXPECT_TRUE(IsSchurStable(c, rho * (1.0 + 1e-4))) << k;
    EXPECT_FALSE(IsSchurStable(c, rho * (1.0 - 1e-4))) << k;
  }
}

TEST(DelayMarginTest, AutomorphismGroupOrders) {
  auto order = [](int n, std::vector<Edge> e) {
    return CalcGraphAutomorphisms(Topology(n, std::move(e))).size();
  };
  EXPECT_EQ(order(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}}), 8u);                   // dihedral D4
  EXPECT_EQ(order(5, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}}), 10u);          // D5
  EXPECT_EQ(order(4, {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}), 24u);  // S4
  EXPECT_EQ(order(4, {{0, 1}, {1, 2}, {2, 3}}), 2u);                           // path
  EXPECT_EQ(order(4, {{0, 1}, {0, 2}, {0, 3}}), 6u);                           // star
  std::vector<Edge> ring64;
  for (int i = 0; i < 64; ++i) ring64.push_back({i, (i + 1) % 64});
  EXPECT_EQ(order(64, ring64), 128u);  // D64
  EXPECT_EQ(order(3, {}), 6u);         // no edges: every permutation
  // Over the cap: identity only (K8 has 8! = 40320 automorphisms).
  std::vector<Edge> k8;
  for (int i = 0; i < 8; ++i) {
    for (int j = i + 1; j < 8; ++j) k8.push_back({i, j});
  }
  EXPECT_EQ(order(8, k8), 1u);
  EXPECT_EQ(CalcGraphAutomorphisms(Topology(8, k8), 50000).size(), 40320u);
  // Against brute force over all permutations on a few irregular graphs.
  for (const auto& [n, edges] : std::vector<std::pair<int, std::vector<Edge>>>{
           {6, {{0, 1}, {0, 2}, {0, 3}, {3, 4}, {4, 5}, {1, 2}}},
           {6, {{0, 1}, {1, 2}, {3, 4}}},
           {7, {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 4}}},
           // The cube Q3 (48 automorphisms) and the triangular prism (12): breadth-first
           // extension alone (without checking every mapped pair) would accept non-automorphisms.
           {8,
            {{0, 1},
             {0, 2},
             {0, 4},
             {1, 3},
             {1, 5},
             {2, 3},
             {2, 6},
             {3, 7},
             {4, 5},
             {4, 6},
             {5, 7},
             {6, 7}}},
           {6, {{0, 1}, {1, 2}, {2, 0}, {3, 4}, {4, 5}, {5, 3}, {0, 3}, {1, 4}, {2, 5}}}}) {
    const Topology t(n, edges);
    std::vector<int> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    std::size_t brute = 0;
    do {
      bool ok = true;
      for (const Edge& e : edges) {
        bool found = false;
        for (const Edge& f : edges) {
          found = found || (f.i == perm[e.i] && f.j == perm[e.j]) ||
                  (f.j == perm[e.i] && f.i == perm[e.j]);
        }
        ok = ok && found;
      }
      brute += ok;
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_EQ(CalcGraphAutomorphisms(t).size(), brute);
  }
  // Every automorphism preserves the spectrum of an assignment mapped through it.
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  const ConstantDelays d = RandomDelays(ring, 3, 99, true, true);
  const double rho = FullPhiRadius(ring, spec.gains, spec.sigma_s, d);
  for (const std::vector<int>& perm : CalcGraphAutomorphisms(ring)) {
    ConstantDelays img = ConstantDelays::Zero(ring);
    for (int i = 0; i < 4; ++i) img.internal[perm[i]] = d.internal[i];
    for (int e = 0; e < 4; ++e) {
      const Edge& ed = ring.edges()[e];
      for (const auto& [from, to] : {std::pair{ed.i, ed.j}, std::pair{ed.j, ed.i}}) {
        const int pf = perm[from], pt = perm[to];
        int pe = -1;
        for (int f = 0; f < 4; ++f) {
          const Edge& fd = ring.edges()[f];
          if ((fd.i == pf && fd.j == pt) || (fd.i == pt && fd.j == pf)) pe = f;
        }
        img.channel[Topology::ChannelId(pe, pf, pt)] = d.channel[Topology::ChannelId(e, from, to)];
      }
    }
    EXPECT_NEAR(FullPhiRadius(ring, spec.gains, spec.sigma_s, img), rho, 1e-9);
  }
}

// Brute force, no symmetry: the worst rho(Phi) over every assignment of the varying delays with
// values in {0..tau}, from the full Phi of error_system.h.
double BruteForceWorst(const Topology& t, const Gains& g, double s, int tau, bool internal,
                       bool channel) {
  const int ni = internal ? t.num_agents() : 0;
  const int nc = channel ? 2 * t.num_edges() : 0;
  std::vector<int> a(ni + nc, 0);
  double worst = 0.0;
  while (true) {
    ConstantDelays d = ConstantDelays::Zero(t);
    for (int i = 0; i < ni; ++i) d.internal[i] = a[i];
    for (int c = 0; c < nc; ++c) d.channel[c] = a[ni + c];
    worst = std::max(worst, FullPhiRadius(t, g, s, d));
    int pos = static_cast<int>(a.size()) - 1;
    while (pos >= 0 && a[pos] == tau) a[pos--] = 0;
    if (pos < 0) break;
    ++a[pos];
  }
  return worst;
}

int BruteForceMargin(const Topology& t, const Gains& g, double s, int cap, bool internal,
                     bool channel, double* worst_next) {
  for (int tau = 0; tau <= cap; ++tau) {
    const double w = BruteForceWorst(t, g, s, tau, internal, channel);
    if (w >= 1.0) {
      *worst_next = w;
      return tau - 1;
    }
  }
  return cap;
}

TEST(DelayMarginTest, PaperInternalMarginMatchesBruteForce) {
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  double worst = 0.0;
  const int want = BruteForceMargin(ring, spec.gains, spec.sigma_s, 5, true, false, &worst);
  DelayMarginOptions o;
  o.tau_cap = 5;
  const DelayMarginResult r =
      CalcConstantDelayMargin(ring, spec.gains, spec.sigma_s, DelayClass::kInternal, o);
  EXPECT_EQ(r.margin, want);
  EXPECT_EQ(r.margin, 2);  // the paper's "tau_m = 2"
  EXPECT_FALSE(r.cap_hit);
  EXPECT_TRUE(r.proven);
  EXPECT_EQ(r.group_order, 8);
  ASSERT_FALSE(r.per_tau.empty());
  EXPECT_TRUE(r.per_tau.back().worst_is_global);
  EXPECT_NEAR(r.worst_rho_at_next, worst, 1e-9);  // the worst over all 4^4 assignments
  EXPECT_NEAR(FullPhiRadius(ring, spec.gains, spec.sigma_s, r.worst_at_next), worst, 1e-9);
}

TEST(DelayMarginTest, PaperChannelMarginMatchesBruteForceAtSmallTau) {
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  double worst = 0.0;
  const int want = BruteForceMargin(ring, spec.gains, spec.sigma_s, 2, false, true, &worst);
  DelayMarginOptions o;
  o.tau_cap = 2;
  const DelayMarginResult r =
      CalcConstantDelayMargin(ring, spec.gains, spec.sigma_s, DelayClass::kChannel, o);
  EXPECT_EQ(r.margin, want);
  EXPECT_TRUE(r.cap_hit);
  EXPECT_TRUE(r.proven);
  for (const TauVerdict& v : r.per_tau) EXPECT_EQ(v.method, "exhaustive");
  // Burnside's count against a direct orbit count at tau = 1: 2^8 channel assignments under D4.
  EXPECT_GT(r.per_tau[1].canonical_assignments, (256.0 - 1.0) / 8.0);
}

TEST(DelayMarginTest, BothMarginMatchesBruteForceOnASmallGraph) {
  // A 3-agent path with stiffer gains, so that instability appears within a few steps.
  const Topology path(3, {{0, 1}, {1, 2}});
  const Gains g{0.6, 0.5};
  for (const auto& [internal, channel, cls] :
       {std::tuple{true, false, DelayClass::kInternal},
        std::tuple{false, true, DelayClass::kChannel}, std::tuple{true, true, DelayClass::kBoth}}) {
    double worst = 0.0;
    const int want = BruteForceMargin(path, g, 0.2, 3, internal, channel, &worst);
    DelayMarginOptions o;
    o.tau_cap = 3;
    const DelayMarginResult r = CalcConstantDelayMargin(path, g, 0.2, cls, o);
    EXPECT_EQ(r.margin, want) << DelayClassName(cls);
    if (!r.cap_hit) {
      EXPECT_NEAR(r.worst_rho_at_next, worst, 1e-9) << DelayClassName(cls);
    }
  }
}

TEST(DelayMarginTest, ExhaustiveSearchFindsWhatTheStructuredFamiliesMiss) {
  // An irregular graph and gains where no structured channel assignment at tau = 1 is unstable
  // but some other assignment is: only the exhaustive pass can find it.
  const Topology t(5, {{0, 1}, {0, 2}, {0, 3}, {3, 4}, {1, 2}});
  const Gains g{1.5144, 0.4079};
  double worst = 0.0;
  const int want = BruteForceMargin(t, g, 0.2, 2, false, true, &worst);
  ASSERT_EQ(want, 0);
  DelayMarginOptions o;
  o.tau_cap = 2;
  const DelayMarginResult r = CalcConstantDelayMargin(t, g, 0.2, DelayClass::kChannel, o);
  EXPECT_EQ(r.margin, want);
  ASSERT_EQ(r.per_tau.size(), 2u);
  EXPECT_LT(r.per_tau[1].worst_structured_rho, 1.0);
  EXPECT_EQ(r.deciding_method, "exhaustive");
  EXPECT_TRUE(r.per_tau[1].worst_is_global);
  EXPECT_NEAR(r.worst_rho_at_next, worst, 1e-9);
  EXPECT_NEAR(FullPhiRadius(t, g, 0.2, r.worst_at_next), worst, 1e-9);
}

TEST(DelayMarginTest, OverBudgetFallsBackToSampling) {
  const SwarmSpec spec = testing::PaperSpec();
  const Topology ring(spec.num_agents, spec.edges);
  DelayMarginOptions o;
  o.tau_cap = 4;
  o.exhaustive_budget = 10;  // forces the sampled search from tau = 1 on
  o.max_samples = 200;
  const DelayMarginResult r =
      CalcConstantDelayMargin(ring, spec.gains, spec.sigma_s, DelayClass::kBoth, o);
  EXPECT_EQ(r.margin, 2);  // the uniform internal delay 3 is a structured counterexample
  EXPECT_FALSE(r.proven);  // tau = 1, 2 were only sampled
  EXPECT_EQ(r.per_tau[1].method, "sampled");
  EXPECT_GE(r.worst_rho_at_next, 1.0);
}

}  // namespace
}  // namespace skein::core

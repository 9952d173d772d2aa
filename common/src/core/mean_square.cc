#include "skein/core/mean_square.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "skein/core/delay_margin.h"
#include "skein/core/mean_square_ring.h"

namespace skein::core {
namespace {

int MaxFixedDelay(const SwarmSpec& spec) {
  int m = 0;
  auto take = [&](const DelaySpec& d) {
    if (d.kind == DelaySpec::Kind::kFixed) m = std::max(m, d.steps);
  };
  take(spec.delays.internal_default);
  for (const auto& d : spec.delays.internal_per_agent) {
    if (d) take(*d);
  }
  take(spec.delays.channel_default);
  for (const auto& o : spec.delays.channel_per_link) take(o.delay);
  return m;
}

// Packed coordinates of a symmetric n x n matrix: (a, b) with a <= b, row by row.
Eigen::VectorXd Pack(const Eigen::MatrixXd& q) {
  const int n = static_cast<int>(q.rows());
  Eigen::VectorXd v(static_cast<Eigen::Index>(n) * (n + 1) / 2);
  Eigen::Index k = 0;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) v[k++] = q(a, b);
  }
  return v;
}

Eigen::MatrixXd Unpack(const Eigen::VectorXd& v, Eigen::Index offset, int n) {
  Eigen::MatrixXd q(n, n);
  Eigen::Index k = offset;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) q(a, b) = q(b, a) = v[k++];
  }
  return q;
}

void PackInto(const Eigen::MatrixXd& q, Eigen::VectorXd* v, Eigen::Index offset) {
  const int n = static_cast<int>(q.rows());
  Eigen::Index k = offset;
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) (*v)[k++] = q(a, b);
  }
}

// Dense eigenvalues of a matrix given column by column.
double DenseRadius(const Eigen::MatrixXd& m) {
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// Krylov size for Arnoldi: about 2 * 10^7 doubles of basis, within [30, 400].
int KrylovSize(Eigen::Index dim) {
  return static_cast<int>(std::min<double>(
      static_cast<double>(dim), std::clamp(2e7 / static_cast<double>(dim), 30.0, 400.0)));
}

MeanSquareRadius Radius(const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*)>& apply,
                        const Eigen::VectorXd& start, const MeanSquareOptions& options) {
  MeanSquareRadius r;
  const Eigen::Index dim = start.size();
  r.dimension = dim;
  if (dim <= options.dense_limit) {
    Eigen::MatrixXd m(dim, dim);
    Eigen::VectorXd e = Eigen::VectorXd::Zero(dim), col(dim);
    for (Eigen::Index k = 0; k < dim; ++k) {
      e[k] = 1.0;
      apply(e, &col);
      m.col(k) = col;
      e[k] = 0.0;
    }
    r.radius = DenseRadius(m);
    r.method = "dense";
    return r;
  }
  const int krylov = options.max_krylov > 0 ? options.max_krylov : KrylovSize(dim);
  const DominantEigenvalue d =
      CalcDominantEigenvalue(apply, start, krylov, options.max_restarts, options.tol);
  r.radius = d.modulus;
  r.residual = d.residual;
  r.converged = d.converged;
  r.method = "arnoldi";
  r.bound = "residual";
  r.error_bound = d.residual;
  return r;
}

// Graph automorphisms that also map every delay law onto an equal one.
std::vector<std::vector<int>> LawPreservingAutomorphisms(const Topology& topology,
                                                         const DelayModel& delays) {
  const int n = topology.num_agents();
  std::vector<int> edge_of(static_cast<std::size_t>(n) * n, -1);
  for (int e = 0; e < topology.num_edges(); ++e) {
    edge_of[topology.edges()[e].i * n + topology.edges()[e].j] = e;
    edge_of[topology.edges()[e].j * n + topology.edges()[e].i] = e;
  }
  std::vector<std::vector<int>> out;
  for (const std::vector<int>& perm : CalcGraphAutomorphisms(topology)) {
    bool ok = true;
    for (int i = 0; i < n && ok; ++i)
      ok = SameDelayLaw(delays.internal_law(i), delays.internal_law(perm[i]));
    for (int e = 0; e < topology.num_edges() && ok; ++e) {
      const Edge& ed = topology.edges()[e];
      for (const auto& [from, to] : {std::pair{ed.i, ed.j}, std::pair{ed.j, ed.i}}) {
        const int pf = perm[from], pt = perm[to];
        ok = ok &&
             SameDelayLaw(delays.channel_law(Topology::ChannelId(e, from, to)),
                          delays.channel_law(Topology::ChannelId(edge_of[pf * n + pt], pf, pt)));
      }
    }
    if (ok) out.push_back(perm);
  }
  return out;
}

// Orbits of unordered index pairs {a <= b} under a permutation group on {0..n-1}.
struct PairOrbits {
  std::vector<int> orbit_of;             // by packed pair index
  std::vector<std::pair<int, int>> rep;  // one pair per orbit
  std::vector<std::vector<std::pair<int, int>>> members;
};

Eigen::Index PackedIndex(int n, int a, int b) {  // a <= b
  return static_cast<Eigen::Index>(a) * n - static_cast<Eigen::Index>(a) * (a - 1) / 2 + (b - a);
}

PairOrbits CalcPairOrbits(int n, const std::vector<std::vector<int>>& group) {
  PairOrbits o;
  o.orbit_of.assign(static_cast<std::size_t>(n) * (n + 1) / 2, -1);
  for (int a = 0; a < n; ++a) {
    for (int b = a; b < n; ++b) {
      if (o.orbit_of[PackedIndex(n, a, b)] >= 0) continue;
      const int id = static_cast<int>(o.rep.size());
      o.rep.emplace_back(a, b);
      o.members.emplace_back();
      for (const std::vector<int>& g : group) {
        int x = g[a], y = g[b];
        if (x > y) std::swap(x, y);
        int& slot = o.orbit_of[PackedIndex(n, x, y)];
        if (slot < 0) {
          slot = id;
          o.members.back().push_back({x, y});
        }
      }
    }
  }
  return o;
}

}  // namespace

std::string ScanDelayLawsName(ScanDelayLaws laws) {
  return laws == ScanDelayLaws::kAllUniform ? "all_uniform" : "keep_fixed";
}

int MinScanTau(const SwarmSpec& spec, ScanDelayLaws laws) {
  return laws == ScanDelayLaws::kAllUniform ? 0 : MaxFixedDelay(spec);
}

SwarmSpec MakeDelayScanSpec(const SwarmSpec& spec, int tau_m, ScanDelayLaws laws) {
  if (tau_m < MinScanTau(spec, laws)) {
    throw std::invalid_argument("MakeDelayScanSpec: tau_m " + std::to_string(tau_m) +
                                " is below the largest fixed delay");
  }
  SwarmSpec s = spec;
  if (laws == ScanDelayLaws::kAllUniform) {
    s.delays.internal_default = {DelaySpec::Kind::kUniform, 0};
    s.delays.internal_per_agent.clear();
    s.delays.channel_default = {DelaySpec::Kind::kUniform, 0};
    s.delays.channel_per_link.clear();
  }
  s.delays.t_m_s = tau_m * spec.sigma_s;
  if (s.tau_m() != tau_m) s.delays.t_m_s = (tau_m - 0.5) * spec.sigma_s;
  if (s.tau_m() != tau_m) throw std::logic_error("MakeDelayScanSpec: cannot represent tau_m");
  return s;
}

MeanSquareOperator::MeanSquareOperator(const Topology& topology, const Gains& gains, double sigma_s,
                                       int tau_m, const DelayModel& delays,
                                       const std::vector<double>& link_survival,
                                       Representation representation)
    : representation_(representation), num_agents_(topology.num_agents()), tau_m_(tau_m) {
  if (delays.tau_m() != tau_m) throw std::invalid_argument("MeanSquareOperator: tau_m mismatch");
  if (static_cast<int>(link_survival.size()) != topology.num_edges()) {
    throw std::invalid_argument("MeanSquareOperator: one survival probability per link");
  }
  const int nn = num_agents_;
  const bool full = representation == Representation::kFull;
  n_ = full ? 2 * nn * (tau_m + 1) : nn * (tau_m + 2);
  c_rows_.resize(n_);
  u_row_.resize(nn);
  g_.resize(static_cast<std::size_t>(nn) * (tau_m + 1));
  if (full) {
    // C: A~ on the diagonal blocks of block row 0, identity shifts below.
    const int block = 2 * nn;
    for (int i = 0; i < nn; ++i) {
      const auto row = 2 * static_cast<std::size_t>(i);
      c_rows_[row] = {{2 * i, 1.0}, {2 * i + 1, sigma_s}};
      c_rows_[row + 1] = {{2 * i + 1, 1.0}};
      u_row_[i] = 2 * i + 1;
    }
    for (int l = 0; l < tau_m; ++l) {
      for (int r = 0; r < block; ++r) c_rows_[block * (l + 1) + r] = {{block * l + r, 1.0}};
    }
    for (int l = 0; l <= tau_m; ++l) {
      for (int j = 0; j < nn; ++j) {
        g_[l * nn + j] = {{block * l + 2 * j, block * l + 2 * j + 1},
                          {sigma_s * gains.k1, sigma_s * gains.k2}};
      }
    }
  } else {
    // Psi: x(t+2) = 2 x(t+1) - x(t) + atoms; blocks m = 0..tau_m+1 hold x(t+1-m).
    for (int i = 0; i < nn; ++i) {
      c_rows_[i] = {{i, 2.0}, {nn + i, -1.0}};
      u_row_[i] = i;
    }
    for (int m = 0; m <= tau_m; ++m) {
      for (int i = 0; i < nn; ++i) c_rows_[nn * (m + 1) + i] = {{nn * m + i, 1.0}};
    }
    for (int l = 0; l <= tau_m; ++l) {
      for (int j = 0; j < nn; ++j) {
        g_[l * nn + j] = {{nn * (l + 1) + j, nn * l + j},
                          {sigma_s * (sigma_s * gains.k1 - gains.k2), sigma_s * gains.k2}};
      }
    }
  }
  // Delay variables: tau_ii of each agent (link part: the degree term) and tau_ji of each channel
  // into i (link part: the edge).
  vars_of_row_.resize(nn);
  const int num_edges = topology.num_edges();
  std::vector<std::vector<int>> edges_of(nn);
  for (int e = 0; e < num_edges; ++e) {
    edges_of[topology.edges()[e].i].push_back(e);
    edges_of[topology.edges()[e].j].push_back(e);
  }
  auto add_var = [&](int i, int j, int link_part, double mean_x, const DelaySpec& law) {
    Variable u;
    u.row = i;
    u.source = j;
    u.link_part = link_part;
    u.mean_x = mean_x;
    std::vector<double> dense(n_, 0.0);
    for (int l = 0; l <= tau_m; ++l) {
      const double p = delays.Probability(law, l);
      u.prob.push_back(p);
      if (p <= 0.0) continue;
      ++num_atoms_;
      const GEntry& g = g_[l * nn + j];
      for (int k = 0; k < 2; ++k) dense[g.index[k]] += p * g.coef[k];
    }
    for (int k = 0; k < n_; ++k) {
      if (dense[k] != 0.0) u.g_bar.emplace_back(k, dense[k]);
    }
    vars_of_row_[i].push_back(static_cast<int>(vars_.size()));
    vars_.push_back(std::move(u));
  };
  for (int i = 0; i < nn; ++i) {
    double mean_degree = 0.0;
    for (const int e : edges_of[i]) mean_degree += link_survival[e];
    add_var(i, i, i, -(1.0 + mean_degree), delays.internal_law(i));
    const int* nb = topology.neighbours_begin(i);
    const int* ne = topology.neighbour_edges_begin(i);
    for (int k = 0; k < topology.degree(i); ++k) {
      add_var(i, nb[k], nn + ne[k], link_survival[ne[k]],
              delays.channel_law(Topology::ChannelId(ne[k], nb[k], i)));
    }
  }
  // E[X X'] for the link parts: X = -(1 + d_i) or X = w_e, with E[w_e w_f] = p_e if e == f else
  // p_e p_f and d_i = sum of the w_e at i.
  auto ew = [&](int e, int f) {
    return e == f ? link_survival[e] : link_survival[e] * link_survival[f];
  };
  const int parts = nn + num_edges;
  exx_.resize(parts, parts);
  for (int a = 0; a < parts; ++a) {
    for (int b = 0; b < parts; ++b) {
      double v;
      if (a < nn && b < nn) {
        double ed_a = 0.0, ed_b = 0.0, edd = 0.0;
        for (const int e : edges_of[a]) ed_a += link_survival[e];
        for (const int f : edges_of[b]) ed_b += link_survival[f];
        for (const int e : edges_of[a]) {
          for (const int f : edges_of[b]) edd += ew(e, f);
        }
        v = 1.0 + ed_a + ed_b + edd;  // E[(1 + d_a)(1 + d_b)]
      } else if (a < nn || b < nn) {
        const int i = a < nn ? a : b;
        const int f = (a < nn ? b : a) - nn;
        double s = link_survival[f];
        for (const int e : edges_of[i]) s += ew(e, f);
        v = -s;  // E[-(1 + d_i) w_f]
      } else {
        v = ew(a - nn, b - nn);
      }
      exx_(a, b) = v;
    }
  }
}

Eigen::MatrixXd MeanSquareOperator::Apply(const Eigen::MatrixXd& q) const {
  const int nn = num_agents_;
  const int nv = static_cast<int>(vars_.size());
  // A = Q C^T (column r of A = Q (row r of C)^T), then T = C A (column by column).
  a_.resize(n_, n_);
  for (int r = 0; r < n_; ++r) {
    auto col = a_.col(r);
    col.setZero();
    for (const auto& [c, val] : c_rows_[r]) col += val * q.col(c);
  }
  Eigen::MatrixXd t(n_, n_);
  for (int r = 0; r < n_; ++r) {
    const double* ac = a_.col(r).data();
    double* tc = t.col(r).data();
    for (int rr = 0; rr < n_; ++rr) {
      double s = 0.0;
      for (const auto& [c, val] : c_rows_[rr]) s += val * ac[c];
      tc[rr] = s;
    }
  }
  // QG = Q G_bar and M = G_bar^T Q G_bar over the delay variables.
  qg_.resize(n_, nv);
  for (int u = 0; u < nv; ++u) {
    auto col = qg_.col(u);
    col.setZero();
    for (const auto& [idx, val] : vars_[u].g_bar) col += val * q.col(idx);
  }
  gqg_.resize(nv, nv);
  for (int v = 0; v < nv; ++v) {
    const double* qc = qg_.col(v).data();
    for (int u = 0; u < nv; ++u) {
      double s = 0.0;
      for (const auto& [idx, val] : vars_[u].g_bar) s += val * qc[idx];
      gqg_(u, v) = s;
    }
  }
  // Cross terms: Y_i = C Q E[r_i], E[r_i] = sum_{u in i} E[X_u] g_bar_u, added to row and column
  // u(i).
  Eigen::VectorXd z(n_), y(n_);
  for (int i = 0; i < nn; ++i) {
    z.setZero();
    for (const int u : vars_of_row_[i]) z += vars_[u].mean_x * qg_.col(u);
    for (int rr = 0; rr < n_; ++rr) {
      double s = 0.0;
      for (const auto& [c, val] : c_rows_[rr]) s += val * z[c];
      y[rr] = s;
    }
    t.row(u_row_[i]) += y.transpose();
    t.col(u_row_[i]) += y;
  }
  // Quadratic terms at (u(i), u(k)).
  for (int i = 0; i < nn; ++i) {
    for (int k = 0; k < nn; ++k) {
      double s = 0.0;
      for (const int u : vars_of_row_[i]) {
        for (const int v : vars_of_row_[k]) {
          s += exx_(vars_[u].link_part, vars_[v].link_part) * gqg_(u, v);
        }
      }
      if (i == k) {
        // The same delay variable: its atoms are exclusive (one lag at a time).
        for (const int u : vars_of_row_[i]) {
          const Variable& var = vars_[u];
          double d = 0.0;
          for (int l = 0; l <= tau_m_; ++l) {
            if (var.prob[l] <= 0.0) continue;
            const GEntry& g = g_[l * nn + var.source];
            double quad = 0.0;
            for (int p = 0; p < 2; ++p) {
              for (int r = 0; r < 2; ++r) quad += g.coef[p] * g.coef[r] * q(g.index[p], g.index[r]);
            }
            d += var.prob[l] * quad;
          }
          s += exx_(var.link_part, var.link_part) * (d - gqg_(u, u));
        }
      }
      t(u_row_[i], u_row_[k]) += s;
    }
  }
  // The result is symmetric up to rounding; symmetrise so that repeated application cannot feed
  // the (meaningless) action of these formulas on antisymmetric rounding residue.
  for (int c = 0; c < n_; ++c) {
    for (int r = c + 1; r < n_; ++r) t(r, c) = t(c, r) = 0.5 * (t(r, c) + t(c, r));
  }
  return t;
}

Eigen::MatrixXd MeanSquareOperator::Mean() const {
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n_, n_);
  for (int r = 0; r < n_; ++r) {
    for (const auto& [col, val] : c_rows_[r]) m(r, col) += val;
  }
  for (const Variable& u : vars_) {
    for (const auto& [idx, val] : u.g_bar) m(u_row_[u.row], idx) += u.mean_x * val;
  }
  return m;
}

std::vector<int> MeanSquareOperator::StatePermutation(const std::vector<int>& agent_perm) const {
  std::vector<int> out(n_);
  const int nn = num_agents_;
  if (representation_ == Representation::kFull) {
    for (int l = 0; l <= tau_m_; ++l) {
      for (int i = 0; i < nn; ++i) {
        for (int c = 0; c < 2; ++c)
          out[2 * nn * l + 2 * i + c] = 2 * nn * l + 2 * agent_perm[i] + c;
      }
    }
  } else {
    for (int m = 0; m <= tau_m_ + 1; ++m) {
      for (int i = 0; i < nn; ++i) out[nn * m + i] = nn * m + agent_perm[i];
    }
  }
  return out;
}

Eigen::MatrixXd CalcInvariantOperatorMatrix(const MeanSquareOperator& op,
                                            const std::vector<std::vector<int>>& group) {
  const int n = op.state_dim();
  const PairOrbits orbits = CalcPairOrbits(n, group);
  const int dim = static_cast<int>(orbits.rep.size());
  Eigen::MatrixXd m(dim, dim);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(n, n);
  for (int o = 0; o < dim; ++o) {
    for (const auto& [a, b] : orbits.members[o]) basis(a, b) = basis(b, a) = 1.0;
    const Eigen::MatrixXd t = op.Apply(basis);
    for (int p = 0; p < dim; ++p) m(p, o) = t(orbits.rep[p].first, orbits.rep[p].second);
    for (const auto& [a, b] : orbits.members[o]) basis(a, b) = basis(b, a) = 0.0;
  }
  return m;
}

DominantEigenvalue CalcDominantEigenvalue(
    const std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*)>& apply,
    const Eigen::VectorXd& start, int max_krylov, int max_restarts, double tol) {
  const Eigen::Index dim = start.size();
  const int m = static_cast<int>(std::min<Eigen::Index>(std::max(max_krylov, 2), dim));
  DominantEigenvalue best;
  Eigen::VectorXd v = start / start.norm();
  Eigen::MatrixXd basis(dim, m + 1);
  Eigen::MatrixXd hess(m + 1, m);
  Eigen::VectorXd w(dim);
  for (int restart = 0; restart <= max_restarts; ++restart) {
    hess.setZero();
    basis.col(0) = v;
    double previous = -1.0;
    int next_check = std::min(m, 20);
    Eigen::VectorXcd ritz_y;
    std::complex<double> theta = 0.0;
    int steps = 0;
    for (int j = 0; j < m; ++j) {
      apply(basis.col(j), &w);
      const double wnorm = w.norm();
      for (int pass = 0; pass < 2; ++pass) {  // classical Gram–Schmidt, twice
        const Eigen::VectorXd hc = basis.leftCols(j + 1).transpose() * w;
        w.noalias() -= basis.leftCols(j + 1) * hc;
        hess.col(j).head(j + 1) += hc;
      }
      const double beta = w.norm();
      hess(j + 1, j) = beta;
      steps = j + 1;
      const bool breakdown = beta <= 1e-13 * std::max(wnorm, 1e-300);
      if (!breakdown) basis.col(j + 1) = w / beta;
      if (!breakdown && steps < next_check && steps < m) continue;
      next_check = std::max(steps + 10, static_cast<int>(1.5 * steps));
      // Ritz values of the current Hessenberg matrix.
      Eigen::EigenSolver<Eigen::MatrixXd> es(hess.topLeftCorner(steps, steps), true);
      int pick = 0;
      for (int k = 1; k < steps; ++k) {
        const std::complex<double> a = es.eigenvalues()[k], b = es.eigenvalues()[pick];
        // Largest modulus; among (near) ties prefer the real, positive one (the Perron root).
        if (std::abs(a) > std::abs(b) * (1.0 + 1e-12) ||
            (std::abs(a) >= std::abs(b) * (1.0 - 1e-12) && a.real() > b.real())) {
          pick = k;
        }
      }
      theta = es.eigenvalues()[pick];
      ritz_y = es.eigenvectors().col(pick);
      ritz_y /= ritz_y.norm();
      const double residual = breakdown ? 0.0 : beta * std::abs(ritz_y[steps - 1]);
      best.modulus = std::abs(theta);
      best.real = theta.real();
      best.imag = theta.imag();
      best.residual = residual;
      best.krylov_dim = steps;
      best.restarts = restart;
      const bool settled = std::abs(best.modulus - previous) <= tol * best.modulus;
      if (breakdown || (settled && residual <= tol * std::max(best.modulus, 1e-300))) {
        best.converged = true;
        return best;
      }
      previous = best.modulus;
      if (breakdown) break;
    }
    // Restart from the dominant Ritz vector (real + imaginary parts for a complex pair).
    const Eigen::VectorXcd x = basis.leftCols(steps).cast<std::complex<double>>() * ritz_y;
    v = x.real();
    if (theta.imag() != 0.0) v += x.imag();
    if (!(v.norm() > 0.0)) v = x.imag();
    v /= v.norm();
  }
  return best;
}

MeanSquareRadius CalcMeanSquareRadius(const SwarmSpec& spec, const Topology& topology,
                                      const MeanSquareOptions& options) {
  const int tau_m = spec.tau_m();
  const DelayModel delays(spec.delays, topology, tau_m);
  const int num_edges = topology.num_edges();
  MeanSquareRadius result;
  const auto rep = options.reduce ? MeanSquareOperator::Representation::kReduced
                                  : MeanSquareOperator::Representation::kFull;
  if (spec.link.kind == LinkModelSpec::Kind::kBernoulli) {
    if (options.reduce && options.use_structure && IsSymmetricRing(topology, delays)) {
      const RingMeanSquareRadius ring = CalcRingMeanSquareRadius(
          topology, spec.gains, spec.sigma_s, delays, spec.link.p, options.ring_tol);
      result.radius = 0.5 * (ring.lower + ring.upper);
      result.error_bound = 0.5 * (ring.upper - ring.lower);
      result.bound = "bracket";
      result.converged = ring.upper - ring.lower <= options.ring_tol * ring.upper * (1.0 + 1e-9);
      result.method = "ring_fourier";
      result.state_dim = topology.num_agents() * (tau_m + 2);
      result.group_order = 2 * topology.num_agents();
      // The blocks of the mean part: one (tau_m + 2)^2 Stein equation per Fourier mode.
      result.dimension = static_cast<long long>(ring.modes) * (tau_m + 2) * (tau_m + 2);
      result.representation = "reduced";
      result.tau_m = tau_m;
      return result;
    }
    const MeanSquareOperator op(topology, spec.gains, spec.sigma_s, tau_m, delays,
                                std::vector<double>(num_edges, spec.link.p), rep);
    const int n = op.state_dim();
    // Symmetry: the law-preserving automorphisms (identity only without reduction).
    std::vector<std::vector<int>> group;
    if (options.reduce) {
      for (const auto& perm : LawPreservingAutomorphisms(topology, delays)) {
        group.push_back(op.StatePermutation(perm));
      }
    } else {
      std::vector<int> id(n);
      for (int k = 0; k < n; ++k) id[k] = k;
      group.push_back(id);
    }
    const PairOrbits orbits = CalcPairOrbits(n, group);
    const auto dim = static_cast<Eigen::Index>(orbits.rep.size());
    if (dim <= options.dense_limit) {
      result.radius = DenseRadius(CalcInvariantOperatorMatrix(op, group));
      result.method = "dense";
      result.dimension = dim;
    } else {
      // Arnoldi on the orbit coordinates (value of the invariant matrix on each orbit).
      auto apply = [&](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
        Eigen::MatrixXd q(n, n);
        for (Eigen::Index o = 0; o < dim; ++o) {
          for (const auto& [a, b] : orbits.members[o]) q(a, b) = q(b, a) = x[o];
        }
        const Eigen::MatrixXd t = op.Apply(q);
        y->resize(dim);
        for (Eigen::Index o = 0; o < dim; ++o)
          (*y)[o] = t(orbits.rep[o].first, orbits.rep[o].second);
      };
      Eigen::VectorXd start = Eigen::VectorXd::Zero(dim);  // the identity matrix
      for (int a = 0; a < n; ++a) start[orbits.orbit_of[PackedIndex(n, a, a)]] = 1.0;
      result = Radius(apply, start, options);
    }
    result.state_dim = n;
    result.group_order = static_cast<int>(group.size());
  } else {
    if (num_edges > options.gilbert_elliott_max_edges) {
      result.available = false;
      result.radius = std::numeric_limits<double>::quiet_NaN();
      result.method = "not_available";
      result.bound = "none";
      result.converged = false;
      result.tau_m = tau_m;
      return result;
    }
    // Markov-jump operator over the joint good/bad state m (bit e set: link e is bad).
    const int modes = 1 << num_edges;
    const LinkModelSpec& g = spec.link;
    std::vector<MeanSquareOperator> ops;
    for (int mode = 0; mode < modes; ++mode) {
      std::vector<double> p(num_edges);
      for (int e = 0; e < num_edges; ++e) p[e] = ((mode >> e) & 1) ? g.p_bad : g.p_good;
      ops.emplace_back(topology, spec.gains, spec.sigma_s, tau_m, delays, p, rep);
    }
    Eigen::MatrixXd trans(modes, modes);  // trans(from, to)
    for (int from = 0; from < modes; ++from) {
      for (int to = 0; to < modes; ++to) {
        double pr = 1.0;
        for (int e = 0; e < num_edges; ++e) {
          const bool fb = (from >> e) & 1, tb = (to >> e) & 1;
          if (fb) {
            pr *= tb ? 1.0 - g.bad_to_good : g.bad_to_good;
          } else {
            pr *= tb ? g.good_to_bad : 1.0 - g.good_to_bad;
          }
        }
        trans(from, to) = pr;
      }
    }
    const int n = ops[0].state_dim();
    const Eigen::Index sym = static_cast<Eigen::Index>(n) * (n + 1) / 2;
    auto apply = [&](const Eigen::VectorXd& x, Eigen::VectorXd* y) {
      y->resize(x.size());
      Eigen::VectorXd mixed(sym);
      for (int to = 0; to < modes; ++to) {
        mixed.setZero();
        for (int from = 0; from < modes; ++from) {
          if (trans(from, to) != 0.0) mixed += trans(from, to) * x.segment(from * sym, sym);
        }
        PackInto(ops[to].Apply(Unpack(mixed, 0, n)), y, to * sym);
      }
    };
    Eigen::VectorXd start(modes * sym);
    const Eigen::VectorXd id = Pack(Eigen::MatrixXd::Identity(n, n));
    for (int mode = 0; mode < modes; ++mode) start.segment(mode * sym, sym) = id;
    result = Radius(apply, start, options);
    result.state_dim = n;
  }
  result.representation = options.reduce ? "reduced" : "full";
  result.tau_m = tau_m;
  return result;
}

MeanSquareScan ScanMeanSquare(const SwarmSpec& spec, const Topology& topology,
                              const MeanSquareOptions& options) {
  MeanSquareScan scan;
  scan.laws = options.laws;
  const bool ge = spec.link.kind == LinkModelSpec::Kind::kGilbertElliott;
  if (ge && topology.num_edges() > options.gilbert_elliott_max_edges) {
    scan.link_method = "not_available";
    scan.margin_proven = false;
    return scan;
  }
  scan.link_method = ge ? "gilbert_elliott_markov_jump" : "bernoulli";
  const int first = MinScanTau(spec, options.laws);
  for (int tau = 0; tau <= options.tau_cap; ++tau) {
    if (tau < first) {
      MeanSquareRadius r;
      r.tau_m = tau;
      r.available = false;
      r.radius = std::numeric_limits<double>::quiet_NaN();
      r.method = "below_fixed_delays";
      r.bound = "none";
      scan.per_tau.push_back(r);
      continue;
    }
    const MeanSquareRadius r =
        CalcMeanSquareRadius(MakeDelayScanSpec(spec, tau, options.laws), topology, options);
    scan.per_tau.push_back(r);
    if (options.progress) {
      std::ostringstream os;
      os << "mean-square tau_m=" << tau << ": rho(T) = " << r.radius << " (" << r.method << ", dim "
         << r.dimension << (r.converged ? "" : ", NOT converged") << ")";
      options.progress(os.str());
    }
    // The verdict rho < 1 (or not) is established only if the radius converged and its error
    // bound does not straddle 1.
    if (!r.converged || !(std::abs(r.radius - 1.0) > r.error_bound)) {
      scan.margin_proven = false;
      scan.unproven_tau.push_back(tau);
    }
    if (!(r.radius < 1.0)) {
      scan.margin = tau - 1;
      return scan;
    }
  }
  scan.margin = options.tau_cap;
  scan.cap_hit = true;
  return scan;
}

}  // namespace skein::core

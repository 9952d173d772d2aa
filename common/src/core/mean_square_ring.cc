#include "skein/core/mean_square_ring.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>

namespace skein::core {
namespace {

using Complex = std::complex<double>;

// A delay variable of row k: its link part X (internal: -(1 + d_k), channel: w_e), the source
// agent j (as an offset from k, not reduced mod N) and the links X depends on (ids mod N: link
// (a, a+1) has id a).
struct RowVariable {
  bool internal;
  int source;
  std::array<int, 2> links;
  int num_links;
};

std::vector<RowVariable> RowVariables(int k, int n) {
  auto id = [n](int a) { return ((a % n) + n) % n; };
  return {{true, k, {id(k - 1), id(k)}, 2},
          {false, k - 1, {id(k - 1), 0}, 1},
          {false, k + 1, {id(k), 0}, 1}};
}

int SharedLinks(const RowVariable& u, const RowVariable& v) {
  int s = 0;
  for (int a = 0; a < u.num_links; ++a) {
    for (int b = 0; b < v.num_links; ++b) s += u.links[a] == v.links[b] ? 1 : 0;
  }
  return s;
}

// Solves lambda Y - R Y R^T = E for upper-triangular R (all n x n, column-major), row by row
// from the bottom: with Z = Y R^T,
// Y_ij (lambda - R_ii R_jj) = E_ij + sum_{k>i} R_ik Z_kj + R_ii sum_{m>j} Y_im R_jm.
void SolveStein(const Eigen::MatrixXcd& r, const Eigen::MatrixXcd& e, double lambda,
                Eigen::MatrixXcd* y, Eigen::MatrixXcd* z) {
  const int n = static_cast<int>(r.rows());
  y->resize(n, n);
  z->resize(n, n);
  std::vector<Complex> t(n);
  for (int i = n - 1; i >= 0; --i) {
    for (int j = 0; j < n; ++j) {
      Complex s = e(i, j);
      for (int k = i + 1; k < n; ++k) s += r(i, k) * (*z)(k, j);
      t[j] = s;
    }
    const Complex rii = r(i, i);
    for (int j = n - 1; j >= 0; --j) {
      Complex s = 0.0;
      for (int m = j + 1; m < n; ++m) s += (*y)(i, m) * r(j, m);
      (*y)(i, j) = (t[j] + rii * s) / (lambda - rii * r(j, j));
    }
    for (int j = 0; j < n; ++j) {
      Complex s = 0.0;
      for (int m = j; m < n; ++m) s += (*y)(i, m) * r(j, m);
      (*z)(i, j) = s;
    }
  }
}

// One Fourier mode: the Schur form A = U R U^* of A(phi), w = U^* e_0 (so that the right-hand
// side E_00 becomes w w^T) and the weights in Schur coordinates U^T W_d U, times the mode's
// multiplicity (1 or 2: phi and -phi) and 1/N.
struct Mode {
  Eigen::MatrixXcd r;
  Eigen::MatrixXcd rhs;
  std::array<Eigen::MatrixXcd, 2> weight;
  double scale = 1.0;
  double cos_phi = 1.0;
};

}  // namespace

bool IsSymmetricRing(const Topology& topology, const DelayModel& delays) {
  const int n = topology.num_agents();
  if (n < 3 || topology.num_edges() != n) return false;
  for (int i = 0; i < n; ++i) {
    if (topology.degree(i) != 2) return false;
    const int* nb = topology.neighbours_begin(i);
    const int a = nb[0], b = nb[1];
    const int next = (i + 1) % n, prev = (i + n - 1) % n;
    if (!((a == next && b == prev) || (a == prev && b == next))) return false;
  }
  for (int i = 1; i < n; ++i) {
    if (!SameDelayLaw(delays.internal_law(i), delays.internal_law(0))) return false;
  }
  for (int c = 1; c < 2 * n; ++c) {
    if (!SameDelayLaw(delays.channel_law(c), delays.channel_law(0))) return false;
  }
  return true;
}

RingMeanSquareRadius CalcRingMeanSquareRadius(const Topology& topology, const Gains& gains,
                                              double sigma_s, const DelayModel& delays, double p,
                                              double rel_tol) {
  if (!IsSymmetricRing(topology, delays)) {
    throw std::invalid_argument("CalcRingMeanSquareRadius: not a symmetric ring");
  }
  const int n = topology.num_agents();
  const int tau_m = delays.tau_m();
  const int big_l = tau_m + 2;
  std::vector<double> p_int(tau_m + 1), p_ch(tau_m + 1);
  for (int l = 0; l <= tau_m; ++l) {
    p_int[l] = delays.Probability(delays.internal_law(0), l);
    p_ch[l] = delays.Probability(delays.channel_law(0), l);
  }
  const double a_lead = sigma_s * gains.k2;
  const double a_lag = sigma_s * (sigma_s * gains.k1 - gains.k2);
  const double var_w = p * (1.0 - p);
  const double mean_x_int = -(1.0 + 2.0 * p);

  // Weights of alpha_d (d = 0, 1) per source offset delta = j_v - j_u in [-2, 3]: alpha_d =
  // sum_delta <w[d][delta], F(delta)>, F(delta)_mm' = f_mm'(delta).
  constexpr int kMinDelta = -2, kDeltas = 6;
  std::array<std::array<Eigen::MatrixXd, kDeltas>, 2> w;
  for (auto& wd : w) {
    for (auto& m : wd) m = Eigen::MatrixXd::Zero(big_l, big_l);
  }
  const std::array<double, 2> coef = {a_lead, a_lag};  // on lags l and l + 1
  const std::vector<RowVariable> row0 = RowVariables(0, n);
  for (int d = 0; d < 2; ++d) {
    const std::vector<RowVariable> rowd = RowVariables(d, n);
    for (std::size_t iu = 0; iu < row0.size(); ++iu) {
      for (std::size_t iv = 0; iv < rowd.size(); ++iv) {
        const RowVariable& u = row0[iu];
        const RowVariable& v = rowd[iv];
        const int shared = SharedLinks(u, v);
        // Cov(X_u, X_v): X_int = -(1 + d), X_ch = w_e, links i.i.d. with variance p (1 - p).
        const double cov = (u.internal == v.internal ? 1.0 : -1.0) * var_w * shared;
        const bool same = d == 0 && iu == iv;
        const double ex2 = u.internal ? 2.0 * var_w + mean_x_int * mean_x_int : p;
        const std::vector<double>& pu = u.internal ? p_int : p_ch;
        const std::vector<double>& pv = v.internal ? p_int : p_ch;
        const int delta = v.source - u.source;
        Eigen::MatrixXd& target = w[d][delta - kMinDelta];
        for (int l = 0; l <= tau_m; ++l) {
          for (int lp = 0; lp <= tau_m; ++lp) {
            // Cov(c_(u,l), c_(v,l')) with c_(u,l) = X_u [tau_u = l].
            double kappa = cov * pu[l] * pv[lp];
            if (same) kappa += ex2 * ((l == lp ? pu[l] : 0.0) - pu[l] * pu[lp]);
            if (kappa == 0.0) continue;
            for (int a = 0; a < 2; ++a) {
              for (int b = 0; b < 2; ++b) target(l + a, lp + b) += kappa * coef[a] * coef[b];
            }
          }
        }
      }
    }
  }

  RingMeanSquareRadius out;
  std::vector<Mode> modes;
  const int half = n / 2;
  for (int s = 0; s <= half; ++s) {
    const double phi = 2.0 * std::numbers::pi * s / n;
    const double cphi = std::cos(phi);
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(big_l, big_l);
    a(0, 0) = 2.0;
    a(0, 1) = -1.0;
    for (int l = 0; l <= tau_m; ++l) {
      const double c = mean_x_int * p_int[l] + 2.0 * p * cphi * p_ch[l];
      a(0, l) += c * a_lead;
      a(0, l + 1) += c * a_lag;
    }
    for (int m = 1; m < big_l; ++m) a(m, m - 1) = 1.0;
    Eigen::ComplexSchur<Eigen::MatrixXcd> schur(a.cast<Complex>());
    Mode mode;
    mode.r = schur.matrixT();
    const Eigen::MatrixXcd& u = schur.matrixU();
    const Eigen::VectorXcd w0 = u.adjoint().col(0);
    mode.rhs = w0 * w0.transpose();
    for (int d = 0; d < 2; ++d) {
      Eigen::MatrixXd wd = Eigen::MatrixXd::Zero(big_l, big_l);
      for (int k = 0; k < kDeltas; ++k) wd += std::cos(phi * (k + kMinDelta)) * w[d][k];
      mode.weight[d] = u.transpose() * wd.cast<Complex>() * u;
    }
    mode.scale = ((s == 0 || 2 * s == n) ? 1.0 : 2.0) / n;
    mode.cos_phi = cphi;
    for (int i = 0; i < big_l; ++i)
      out.mean_radius = std::max(out.mean_radius, std::norm(mode.r(i, i)));
    modes.push_back(std::move(mode));
  }
  out.modes = static_cast<int>(modes.size());

  // rho(K(lambda)) for lambda > rho(D).
  Eigen::MatrixXcd y, z;
  auto gain = [&](double lambda) {
    Eigen::Matrix2d k = Eigen::Matrix2d::Zero();
    for (const Mode& mode : modes) {
      SolveStein(mode.r, mode.rhs, lambda, &y, &z);
      for (int d = 0; d < 2; ++d) {
        const double v = mode.scale * (mode.weight[d].cwiseProduct(y)).sum().real();
        k(d, 0) += v;
        k(d, 1) += 2.0 * mode.cos_phi * v;
      }
    }
    const double tr = k.trace(), det = k.determinant();
    const double disc = tr * tr / 4.0 - det;
    if (disc >= 0.0)
      return std::max(std::abs(tr / 2.0 + std::sqrt(disc)), std::abs(tr / 2.0 - std::sqrt(disc)));
    return std::sqrt(det);  // complex pair: |mu|^2 = det
  };
  double lo = out.mean_radius;
  double step = std::max(1e-3, 1e-2 * lo);
  double hi = lo + step;
  while (!(gain(hi) < 1.0)) {
    lo = hi;
    step *= 2.0;
    hi = lo + step;
    if (!std::isfinite(hi)) throw std::runtime_error("CalcRingMeanSquareRadius: no upper bound");
  }
  while (hi - lo > rel_tol * hi) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (gain(mid) < 1.0 ? hi : lo) = mid;
    ++out.bisections;
  }
  out.lower = lo;
  out.upper = hi;
  return out;
}

}  // namespace skein::core

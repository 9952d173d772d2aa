#include "skein/core/ring_delay_radius.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <vector>

namespace skein::core {
namespace {

using Complex = std::complex<double>;

constexpr double kPi = 3.141592653589793238462643383279502884;
// An interval is bisected while its argument change exceeds this (a zero within about the
// interval's length of the circle turns the argument by about pi inside it).
constexpr double kMaxArgStep = kPi / 4.0;
// The sampled winding number must be this close to an integer.
constexpr double kIntegerSlack = 0.25;
// ... and while |ln|f|| changes by more than this (an off-centre zero near the circle; two zeros
// that turn the argument by 2 pi in one interval almost never sit symmetrically in it).
constexpr double kMaxLogAbsStep = 2.0;

Complex Div(Complex a, Complex b) {
  const double inv = 1.0 / (b.real() * b.real() + b.imag() * b.imag());
  return {(a.real() * b.real() + a.imag() * b.imag()) * inv,
          (a.imag() * b.real() - a.real() * b.imag()) * inv};
}

double Abs1(Complex a) { return std::abs(a.real()) + std::abs(a.imag()); }

// det M(z) as unit * exp(log_abs); ok is false for an exactly zero pivot.
struct LogDet {
  double log_abs = 0.0;
  Complex unit{1.0, 0.0};
  bool ok = true;
};

// A running complex product kept in range by powers of two.
struct ScaledProduct {
  Complex value{1.0, 0.0};
  int exponent = 0;
  void Mul(Complex x) {
    value *= x;
    const double m = Abs1(value);
    if (m > 0x1p200 || m < 0x1p-200) {
      int e = 0;
      std::frexp(m, &e);
      value = Complex(std::ldexp(value.real(), -e), std::ldexp(value.imag(), -e));
      exponent += e;
    }
  }
};

}  // namespace

struct RingDelayRadiusSolver::Prepared {
  std::vector<int> t_self, t_prev, t_next;  // per cycle position
  int max_delay = 0;
  int grid = 0;        // initial intervals on the half circle
  double bound = 0.0;  // row-sum bound on rho
  mutable std::vector<Complex> inv_pow, d, du, dl, b;
};

RingDelayRadiusSolver::RingDelayRadiusSolver(const Topology& topology, const Gains& gains,
                                             double sigma_s)
    : n_(topology.num_agents()),
      c0_(sigma_s * (sigma_s * gains.k1 - gains.k2)),
      c1_(sigma_s * gains.k2) {
  if (n_ < 3 || topology.num_edges() != n_) return;
  for (int i = 0; i < n_; ++i) {
    if (topology.degree(i) != 2) return;
  }
  // Walk the cycle from agent 0; it must visit every agent once.
  auto channel = [&](int from, int to) {
    for (int q = 0; q < 2; ++q) {
      if (topology.neighbours_begin(to)[q] == from) {
        return Topology::ChannelId(topology.neighbour_edges_begin(to)[q], from, to);
      }
    }
    return -1;
  };
  std::vector<char> seen(n_, 0);
  int prev = -1, cur = 0;
  for (int k = 0; k < n_; ++k) {
    if (seen[cur]) return;
    seen[cur] = 1;
    cycle_.push_back(cur);
    const int* nb = topology.neighbours_begin(cur);
    const int next = nb[0] != prev ? nb[0] : nb[1];
    if (next == prev) return;  // a double edge
    prev = cur;
    cur = next;
  }
  if (cur != 0) return;
  for (int k = 0; k < n_; ++k) {
    const int a = cycle_[k];
    const int p = cycle_[(k + n_ - 1) % n_], x = cycle_[(k + 1) % n_];
    ch_prev_.push_back(channel(p, a));
    ch_next_.push_back(channel(x, a));
    if (ch_prev_.back() < 0 || ch_next_.back() < 0) return;
  }
  ok_ = true;
}

void RingDelayRadiusSolver::Prepare(const ConstantDelays& d, Prepared* p) const {
  p->t_self.resize(n_);
  p->t_prev.resize(n_);
  p->t_next.resize(n_);
  std::vector<int> lags(n_, 0);
  p->max_delay = 0;
  for (int k = 0; k < n_; ++k) {
    const int a = cycle_[k];
    p->t_self[k] = d.internal[a];
    p->t_prev[k] = d.channel[ch_prev_[k]];
    p->t_next[k] = d.channel[ch_next_[k]];
    lags[k] = std::max(lags[k], p->t_self[k]);
    lags[(k + n_ - 1) % n_] = std::max(lags[(k + n_ - 1) % n_], p->t_prev[k]);
    lags[(k + 1) % n_] = std::max(lags[(k + 1) % n_], p->t_next[k]);
    p->max_delay = std::max({p->max_delay, p->t_self[k], p->t_prev[k], p->t_next[k]});
  }
  int degree = 0;
  for (const int l : lags) degree += l + 2;
  p->grid = std::max(256, 2 * degree);
  // Row sums of the compact companion: |2| + |-1| + (3 + 1 + 1)(|lead| + |lag|), shift rows 1.
  p->bound = std::max(1.0, 3.0 + 5.0 * (std::abs(c0_) + std::abs(c1_))) * (1.0 + 1e-12);
  p->inv_pow.resize(p->max_delay + 1);
  p->d.resize(n_);
  p->du.resize(n_);
  p->dl.resize(n_);
  p->b.resize(n_);
}

namespace {

// det M(z) for the ring in cycle order (row k: diagonal, cycle[k-1] and cycle[k+1] columns). The
// first n - 1 rows and columns are tridiagonal (A); the last column B and row C touch only the
// first and last of them. det M = det A (E - C A^-1 B), A by tridiagonal LU with partial pivoting
// (as LAPACK's zgtsv), A^-1 B in the same sweep.
template <typename P>
LogDet EvalDet(const P& p, int n, double c0, double c1, Complex z) {
  const Complex zinv = Div(1.0, z);
  p.inv_pow[0] = 1.0;
  for (int t = 1; t <= p.max_delay; ++t) p.inv_pow[t] = p.inv_pow[t - 1] * zinv;
  const Complex zm1 = z - 1.0;
  const Complex diag = zm1 * zm1;
  const Complex q = c0 + c1 * z;
  const Complex q3 = 3.0 * q;
  auto a_of = [&](int k) { return diag + q3 * p.inv_pow[p.t_self[k]]; };
  auto l_of = [&](int k) { return -q * p.inv_pow[p.t_prev[k]]; };  // column k - 1
  auto u_of = [&](int k) { return -q * p.inv_pow[p.t_next[k]]; };  // column k + 1
  const int m = n - 1;                                             // size of A
  auto& d = p.d;
  auto& du = p.du;
  auto& dl = p.dl;  // sub-diagonal, then the second super-diagonal fill
  auto& b = p.b;
  for (int k = 0; k < m; ++k) {
    d[k] = a_of(k);
    du[k] = k + 1 < m ? u_of(k) : Complex(0.0);
    dl[k] = k + 1 < m ? l_of(k + 1) : Complex(0.0);
    b[k] = 0.0;
  }
  b[0] = l_of(0);           // M[0][n-1]
  b[m - 1] += u_of(m - 1);  // M[n-2][n-1]
  ScaledProduct det;
  bool negate = false;
  for (int k = 0; k + 1 < m; ++k) {
    if (Abs1(d[k]) >= Abs1(dl[k])) {
      if (d[k] == 0.0) return {0.0, 1.0, false};
      const Complex mult = Div(dl[k], d[k]);
      d[k + 1] -= mult * du[k];
      b[k + 1] -= mult * b[k];
      dl[k] = 0.0;
    } else {
      const Complex mult = Div(d[k], dl[k]);
      d[k] = dl[k];
      const Complex temp = d[k + 1];
      d[k + 1] = du[k] - mult * temp;
      if (k + 2 < m) {
        dl[k] = du[k + 1];
        du[k + 1] = -mult * dl[k];
      } else {
        dl[k] = 0.0;
      }
      du[k] = temp;
      const Complex tb = b[k];
      b[k] = b[k + 1];
      b[k + 1] = tb - mult * b[k];
      negate = !negate;
    }
    det.Mul(d[k]);
  }
  if (d[m - 1] == 0.0) return {0.0, 1.0, false};
  det.Mul(d[m - 1]);
  // Back substitution: x = A^-1 B (overwrites b).
  b[m - 1] = Div(b[m - 1], d[m - 1]);
  if (m >= 2) b[m - 2] = Div(b[m - 2] - du[m - 2] * b[m - 1], d[m - 2]);
  for (int k = m - 3; k >= 0; --k) {
    b[k] = Div(b[k] - du[k] * b[k + 1] - dl[k] * b[k + 2], d[k]);
  }
  const Complex schur = a_of(n - 1) - (u_of(n - 1) * b[0] + l_of(n - 1) * b[m - 1]);
  if (schur == 0.0) return {0.0, 1.0, false};
  det.Mul(schur);
  if (negate) det.value = -det.value;
  const double mag = std::abs(det.value);
  LogDet out;
  out.log_abs = std::log(mag) + det.exponent * 0.69314718055994530942;
  out.unit = det.value / mag;
  return out;
}

double ArgStep(Complex from, Complex to) {
  const Complex r = to * std::conj(from);
  return std::atan2(r.imag(), r.real());
}

}  // namespace

RingDelayRadiusSolver::Count RingDelayRadiusSolver::CountOn(const Prepared& p, double r) const {
  Count out;
  struct Node {
    double theta;
    Complex unit;
    double log_abs;
    double slope;  // d arg f / d theta, by a forward difference
  };
  const double eps = 1e-7 / p.grid;
  auto eval = [&](double theta, Node* node) {
    out.evaluations += 2;
    const LogDet v = EvalDet(p, n_, c0_, c1_, std::polar(r, theta));
    const LogDet w = EvalDet(p, n_, c0_, c1_, std::polar(r, theta + eps));
    node->theta = theta;
    node->unit = v.unit;
    node->log_abs = v.log_abs;
    node->slope = ArgStep(v.unit, w.unit) / eps;
    return v.ok && w.ok;
  };
  const int k0 = p.grid;
  double total = 0.0, steepest = 0.0;
  Node left{};
  if (!eval(0.0, &left)) return out;
  std::vector<Node> stack;  // right ends still to reach, the nearest last
  for (int k = 1; k <= k0; ++k) {
    Node right{};
    if (!eval(kPi * k / k0, &right)) return out;
    stack.push_back(right);
    while (!stack.empty()) {
      const Node& target = stack.back();
      const double step = ArgStep(left.unit, target.unit);
      const double width = target.theta - left.theta;
      // The trapezoid of the slopes must agree with the step: a hidden turn of 2 pi (several
      // zeros near the circle in one interval) shows in the slopes at its ends.
      const double predicted = 0.5 * width * (left.slope + target.slope);
      if (std::abs(step) > kMaxArgStep || std::abs(predicted - step) > kMaxArgStep ||
          std::abs(target.log_abs - left.log_abs) > kMaxLogAbsStep) {
        const double mid = 0.5 * (left.theta + target.theta);
        if (!(mid > left.theta && mid < target.theta) || width < 1e-14) return out;
        Node m{};
        if (!eval(mid, &m)) return out;
        stack.push_back(m);
        continue;
      }
      total += step;
      if (step / width < steepest)
        steepest = step / width, out.theta_drop = 0.5 * (left.theta + target.theta);
      left = target;
      stack.pop_back();
    }
  }
  const double wind = total / kPi;  // the lower half mirrors the upper
  const double rounded = std::round(wind);
  if (std::abs(wind - rounded) > kIntegerSlack) return out;
  out.outside = 2 * n_ - static_cast<int>(rounded);
  if (out.outside < 0) out.outside = -1;
  return out;
}

int RingDelayRadiusSolver::CountOutside(const ConstantDelays& delays, double r) const {
  Prepared p;
  Prepare(delays, &p);
  return CountOn(p, r).outside;
}

std::complex<double> RingDelayRadiusSolver::Determinant(const ConstantDelays& delays,
                                                        std::complex<double> z) const {
  Prepared p;
  Prepare(delays, &p);
  const LogDet v = EvalDet(p, n_, c0_, c1_, z);
  return v.ok ? std::exp(v.log_abs) * v.unit : Complex(0.0);
}

RingDelayRadius RingDelayRadiusSolver::Radius(const ConstantDelays& delays, double rel_tol) const {
  Prepared p;
  Prepare(delays, &p);
  RingDelayRadius out;
  double lo = 0.0, hi = p.bound;
  double zero_modulus = 0.0;  // the largest zero found (the bracket's lower end must be one)
  bool have_zero = false;
  // Secant iteration on det M from z0 (ratios of determinants only, so no overflow).
  auto secant = [&](Complex z0, double* modulus) {
    Complex za = z0 * (1.0 + 1e-6), zb = z0;
    LogDet fa = EvalDet(p, n_, c0_, c1_, za);
    LogDet fb = EvalDet(p, n_, c0_, c1_, zb);
    out.evaluations += 2;
    for (int it = 0; it < 60 && fa.ok && fb.ok; ++it) {
      // R = f(zb) / f(za); zc = zb - (zb - za) R / (R - 1).
      const Complex ratio = std::exp(fb.log_abs - fa.log_abs) * fb.unit * std::conj(fa.unit);
      const Complex zc = zb - (zb - za) * Div(ratio, ratio - 1.0);
      if (!std::isfinite(zc.real()) || !std::isfinite(zc.imag()) || std::abs(zc) > p.bound) {
        return false;
      }
      if (std::abs(zc - zb) <= 1e-14 * std::abs(zb)) {
        // A zero: |f| there is far below |f| at a relative distance 1e-6 (the secant can also
        // stall where f merely varies slowly).
        const LogDet at = EvalDet(p, n_, c0_, c1_, zc);
        const LogDet near = EvalDet(p, n_, c0_, c1_, zc * (1.0 + 1e-6));
        out.evaluations += 2;
        if (!(at.log_abs < near.log_abs - 6.9)) return false;
        *modulus = std::abs(zc);
        return true;
      }
      za = zb, fa = fb;
      zb = zc;
      fb = EvalDet(p, n_, c0_, c1_, zb);
      ++out.evaluations;
    }
    return false;
  };
  double r = std::min(1.0, 0.5 * hi);
  bool nudged = false;
  for (int iter = 0; iter < 80; ++iter) {
    const Count c = CountOn(p, r);
    ++out.circles;
    out.evaluations += c.evaluations;
    if (c.outside < 0) {
      if (nudged) return out;  // unreliable twice: not converged
      nudged = true;
      r *= 1.0 + 1e-7;
      continue;
    }
    nudged = false;
    bool improved = false;
    if (c.outside == 0) {
      hi = std::min(hi, r);
    } else {
      lo = std::max(lo, r);
      double modulus = 0.0;
      if (secant(std::polar(r, c.theta_drop), &modulus) && modulus > lo && modulus < hi) {
        lo = zero_modulus = std::max(zero_modulus, modulus);
        have_zero = improved = true;
      }
    }
    if (hi - lo <= rel_tol * hi) break;
    // Just above a zero found with at most one conjugate pair outside the circle (a count of 0
    // there makes it the largest), else bisect.
    r = improved && c.outside <= 2 ? std::min(lo * (1.0 + 0.5 * rel_tol), 0.5 * (lo + hi))
                                   : 0.5 * (lo + hi);
  }
  // Converged only if a zero found lies within the tolerance of the count's upper end (a count
  // that wrongly claims a zero outside shows up as a gap between them).
  out.rho = have_zero ? zero_modulus : 0.5 * (lo + hi);
  out.upper = hi;
  out.converged = have_zero && hi - zero_modulus <= rel_tol * hi;
  return out;
}

}  // namespace skein::core

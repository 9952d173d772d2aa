#include "skein/core/spectral_bound.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "skein/core/random.h"

namespace skein::core {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr std::uint64_t kLanczosStartSeed = 0x1a2c705ULL;  // any fixed value: deterministic runs

double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// The Lanczos tridiagonal T: diagonal alpha (k entries), off-diagonal beta (k - 1 entries).
//
// The number of eigenvalues of T above x: the negative pivots of the LDL^T factorisation of
// x I - T (Sylvester's law of inertia), O(k).
int CountAbove(const std::vector<double>& alpha, const std::vector<double>& beta, double x) {
  int count = 0;
  double d = 1.0;
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    const double b2 = i > 0 ? beta[i - 1] * beta[i - 1] : 0.0;
    d = (x - alpha[i]) - (i > 0 ? b2 / d : 0.0);
    if (d == 0.0) d = -kEps * (std::abs(x) + 1.0);  // a zero pivot: perturb, as LAPACK's dstebz
    if (d < 0.0) ++count;
  }
  return count;
}

// The largest eigenvalue of T by Sturm bisection inside its Gershgorin interval, O(k log(1/eps)).
double TopRitzValue(const std::vector<double>& alpha, const std::vector<double>& beta) {
  double lo = alpha[0], hi = alpha[0];
  for (std::size_t i = 0; i < alpha.size(); ++i) {
    const double r =
        (i > 0 ? std::abs(beta[i - 1]) : 0.0) + (i < beta.size() ? std::abs(beta[i]) : 0.0);
    lo = std::min(lo, alpha[i] - r);
    hi = std::max(hi, alpha[i] + r);
  }
  for (int it = 0; it < 200 && hi - lo > 4.0 * kEps * std::max(std::abs(lo), std::abs(hi)); ++it) {
    const double mid = 0.5 * (lo + hi);
    (CountAbove(alpha, beta, mid) > 0 ? lo : hi) = mid;
  }
  return hi;
}

// Its eigenvector by inverse iteration on mu I - T with mu just above theta, which is positive
// definite, so the LDL^T factorisation needs no pivoting; O(k) per iteration.
std::vector<double> TopRitzVector(const std::vector<double>& alpha, const std::vector<double>& beta,
                                  double theta) {
  const std::size_t k = alpha.size();
  std::vector<double> d(k), l(k, 0.0), x(k, 1.0);
  double delta = 1e-10 * (std::abs(theta) + 1.0);
  for (bool definite = false; !definite; delta *= 10.0) {
    const double mu = theta + delta;
    definite = true;
    for (std::size_t i = 0; i < k && definite; ++i) {
      d[i] = mu - alpha[i];
      if (i > 0) {
        l[i - 1] = -beta[i - 1] / d[i - 1];
        d[i] -= beta[i - 1] * beta[i - 1] / d[i - 1];
      }
      definite = d[i] > 0.0;
    }
  }
  for (int it = 0; it < 3; ++it) {
    for (std::size_t i = 1; i < k; ++i) x[i] -= l[i - 1] * x[i - 1];
    for (std::size_t i = 0; i < k; ++i) x[i] /= d[i];
    for (std::size_t i = k - 1; i-- > 0;) x[i] -= l[i] * x[i + 1];
    double norm = 0.0;
    for (const double v : x) norm = std::max(norm, std::abs(v));
    for (double& v : x) v /= norm;
  }
  return x;
}

// Collatz–Wielandt: for the nonnegative symmetric P = I + Q and any positive x,
// lambda_max(P) <= max_i (P x)_i / x_i. Power iterations from x = degrees (1 where isolated) make
// the ratio tighter; the smallest seen is returned, widened by its rounding: (P x)_i sums d_i + 2
// positive terms (relative error <= (d_i + 2) eps), the division adds one more eps.
double CollatzWielandtBound(const Topology& t, int max_iterations, int* iterations) {
  const int n = t.num_agents();
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) x[i] = t.degree(i) > 0 ? t.degree(i) : 1.0;
  double best = std::numeric_limits<double>::infinity();
  *iterations = 0;
  for (int it = 0; it < std::max(1, max_iterations); ++it) {
    double hi = 0.0, lo = std::numeric_limits<double>::infinity(), scale = 0.0;
    for (int i = 0; i < n; ++i) {
      double s = (1.0 + t.degree(i)) * x[i];
      for (const int* j = t.neighbours_begin(i); j != t.neighbours_end(i); ++j) s += x[*j];
      y[i] = s;
      const double ratio = s / x[i];
      hi = std::max(hi, ratio);
      lo = std::min(lo, ratio);
      scale = std::max(scale, s);
    }
    best = std::min(best, hi);
    *iterations = it + 1;
    // lo <= lambda_max(P): once the ratios agree to rounding, no iteration can do better.
    if (hi - lo <= 1e-13 * hi) break;
    for (int i = 0; i < n; ++i) x[i] = y[i] / scale;  // stays positive: every term is
  }
  return best * (1.0 + (t.max_degree() + 4) * kEps);
}

// Rayleigh quotient of y for I + L, as sums of nonnegative terms: y^T (I + L) y = sum_i y_i^2 +
// sum over edges (y_i - y_j)^2. Returns the quotient lowered by its worst-case rounding (each sum
// of m nonnegative terms has relative error <= m eps; squares and differences add 3 eps).
double RayleighQuotientLowerBound(const Topology& t, const std::vector<double>& y) {
  double norm2 = 0.0, edges2 = 0.0;
  for (const double v : y) norm2 += v * v;
  for (const Edge& e : t.edges()) {
    const double d = y[e.i] - y[e.j];
    edges2 += d * d;
  }
  if (!(norm2 > 0.0)) return 1.0;
  const double q = (norm2 + edges2) / norm2;
  const double terms = static_cast<double>(t.num_agents()) + t.num_edges();
  return q * (1.0 - (2.0 * terms + 16.0) * kEps);
}

}  // namespace

double CalcAndersonMorleyBound(const Topology& topology) {
  int bound = 0;
  for (const Edge& e : topology.edges()) {
    bound = std::max(bound, topology.degree(e.i) + topology.degree(e.j));
  }
  return bound;
}

void ApplyShiftedLaplacian(const Topology& t, const std::vector<double>& x,
                           std::vector<double>* y) {
  const int n = t.num_agents();
  y->resize(n);
  for (int i = 0; i < n; ++i) {
    double s = (1.0 + t.degree(i)) * x[i];
    for (const int* j = t.neighbours_begin(i); j != t.neighbours_end(i); ++j) s -= x[*j];
    (*y)[i] = s;
  }
}

LambdaTopEnclosure EncloseLambdaTop(const Topology& t, const EnclosureOptions& options) {
  LambdaTopEnclosure out;
  const int n = t.num_agents();
  if (t.num_edges() == 0) {  // I + L = I
    out.upper_method = "anderson_morley";
    return out;
  }
  // Upper bound.
  const double am = 1.0 + CalcAndersonMorleyBound(t);  // exact: an integer
  const double cw = CollatzWielandtBound(t, options.max_power_iterations, &out.power_iterations);
  out.upper = std::min(am, cw);
  out.upper_method = cw < am ? "collatz_wielandt" : "anderson_morley";

  out.lower =
      std::min(2.0 + t.max_degree(), out.upper);  // Grone–Merris: lambda_max(L) >= d_max + 1
  if (options.max_lanczos_steps < 1) return out;

  // Lanczos on I + L without reorthogonalisation (three vectors): the first pass builds T, the
  // second regenerates the same basis (the same operations, so the same vectors) and sums the Ritz
  // vector. Lost orthogonality only duplicates converged Ritz values; the bound below uses the
  // Rayleigh quotient of the Ritz vector itself, valid for any vector.
  const int max_steps = std::min(n, options.max_lanczos_steps);
  std::vector<double> start(n);
  for (int i = 0; i < n; ++i) {
    start[i] = 2.0 * ToUnit(SplitMix64(kLanczosStartSeed + static_cast<std::uint64_t>(i))) - 1.0;
  }
  const double start_norm = std::sqrt(Dot(start, start));
  for (double& v : start) v /= start_norm;
  std::vector<double> alpha, beta;
  std::vector<double> v_prev(n, 0.0), v = start, w(n);
  double previous_top = 0.0;
  for (int j = 0; j < max_steps; ++j) {
    ApplyShiftedLaplacian(t, v, &w);
    const double b_prev = j > 0 ? beta[j - 1] : 0.0;
    for (int i = 0; i < n; ++i) w[i] -= b_prev * v_prev[i];
    const double a = Dot(v, w);
    for (int i = 0; i < n; ++i) w[i] -= a * v[i];
    alpha.push_back(a);
    const double b = std::sqrt(Dot(w, w));
    if (j + 1 == max_steps || b <= 1e-12 * out.upper) break;  // the budget, or an invariant space
    if ((j + 1) % 10 == 0) {
      const double top = TopRitzValue(alpha, beta);
      if (std::abs(top - previous_top) <= options.lanczos_tolerance * top) break;
      previous_top = top;
    }
    beta.push_back(b);
    v_prev.swap(v);
    for (int i = 0; i < n; ++i) v[i] = w[i] / b;
  }
  const int k = static_cast<int>(alpha.size());
  beta.resize(static_cast<std::size_t>(k - 1));
  const std::vector<double> s = TopRitzVector(alpha, beta, TopRitzValue(alpha, beta));
  std::vector<double> y(n, 0.0);
  std::fill(v_prev.begin(), v_prev.end(), 0.0);
  v = start;
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < n; ++i) y[i] += s[j] * v[i];
    if (j + 1 == k) break;
    ApplyShiftedLaplacian(t, v, &w);
    const double b_prev = j > 0 ? beta[j - 1] : 0.0;
    for (int i = 0; i < n; ++i) w[i] -= b_prev * v_prev[i];
    for (int i = 0; i < n; ++i) w[i] -= alpha[j] * v[i];
    v_prev.swap(v);
    for (int i = 0; i < n; ++i) v[i] = w[i] / beta[j];
  }
  out.lanczos_steps = k;
  const double y_norm2 = Dot(y, y);
  ApplyShiftedLaplacian(t, y, &w);
  out.ritz = Dot(y, w) / y_norm2;
  double r2 = 0.0;
  for (int i = 0; i < n; ++i) r2 += (w[i] - out.ritz * y[i]) * (w[i] - out.ritz * y[i]);
  out.residual = std::sqrt(r2 / y_norm2);
  out.lower = std::min(std::max(out.lower, RayleighQuotientLowerBound(t, y)), out.upper);
  return out;
}

}  // namespace skein::core

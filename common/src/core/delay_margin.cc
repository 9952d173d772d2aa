#include "skein/core/delay_margin.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "skein/core/random.h"
#include "skein/core/ring_delay_radius.h"

namespace skein::core {
namespace {

using Complex = std::complex<double>;

// The Schur–Cohn certificate is used only up to this characteristic-polynomial degree; beyond it
// the coefficients (which grow like binomials) lose too much accuracy and eigenvalues are used.
constexpr int kFastDegreeLimit = 40;
// A certificate "rho < r" is accepted only if the polynomial is Schur stable at radius
// r * (1 - kCertifyMargin); the margin absorbs rounding in the coefficients (measured root-radius
// errors reach 1e-6 relative for clustered roots at degree 20-44, so 1e-4 leaves a wide margin).
constexpr double kCertifyMargin = 1e-4;
// Cost model of RingDelayRadiusSolver in the flop units of Cost (measured at N = 256 against dense
// eigenvalues of dimension 515: 1.2 s; a winding count 0.11-0.2 s, a Radius to 1e-10 14-20
// counts): per count about 6 determinant evaluations per initial interval of the grid
// max(256, 2 degree), each about 240 flops per agent.
constexpr double kRingFlopsPerAgentEval = 240.0;
constexpr double kRingEvalsPerInterval = 6.0;
constexpr double kRingCountsPerRadius = 18.0;

double Power(double base, int exponent) {
  double r = 1.0;
  for (int k = 0; k < exponent; ++k) r *= base;
  return r;
}

// Determinant of a small dense complex matrix (row-major, n x n) by Gaussian elimination with
// partial pivoting (pivot on |re| + |im|); destroys `a`. Plain real arithmetic keeps it free of the
// library calls behind std::abs and complex division.
Complex SmallDeterminant(Complex* a, int n) {
  double det_re = 1.0, det_im = 0.0;
  for (int c = 0; c < n; ++c) {
    int piv = c;
    double best = std::abs(a[c * n + c].real()) + std::abs(a[c * n + c].imag());
    for (int r = c + 1; r < n; ++r) {
      const double v = std::abs(a[r * n + c].real()) + std::abs(a[r * n + c].imag());
      if (v > best) best = v, piv = r;
    }
    if (best == 0.0) return 0.0;
    if (piv != c) {
      for (int k = 0; k < n; ++k) std::swap(a[c * n + k], a[piv * n + k]);
      det_re = -det_re, det_im = -det_im;
    }
    const double dr = a[c * n + c].real(), di = a[c * n + c].imag();
    const double t = det_re * dr - det_im * di;
    det_im = det_re * di + det_im * dr;
    det_re = t;
    const double inv_norm = 1.0 / (dr * dr + di * di);
    const double ir = dr * inv_norm, ii = -di * inv_norm;  // 1 / d
    for (int r = c + 1; r < n; ++r) {
      const double xr = a[r * n + c].real(), xi = a[r * n + c].imag();
      const double fr = xr * ir - xi * ii, fi = xr * ii + xi * ir;
      if (fr == 0.0 && fi == 0.0) continue;
      for (int k = c + 1; k < n; ++k) {
        const double yr = a[c * n + k].real(), yi = a[c * n + k].imag();
        a[r * n + k] -= Complex(fr * yr - fi * yi, fr * yi + fi * yr);
      }
    }
  }
  return {det_re, det_im};
}

// Per-topology data shared by all evaluations.
struct Neighbour {
  int j;
  int channel;  // channel j -> i
};

class Evaluator {
 public:
  Evaluator(const Topology& topology, const Gains& gains, double sigma_s, bool structured = true)
      : topology_(topology),
        gains_(gains),
        sigma_(sigma_s),
        n_(topology.num_agents()),
        structured_(structured) {
    in_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      const int* nb = topology.neighbours_begin(i);
      const int* ne = topology.neighbour_edges_begin(i);
      for (int k = 0; k < topology.degree(i); ++k) {
        in_[i].push_back({nb[k], Topology::ChannelId(ne[k], nb[k], i)});
      }
    }
  }

  int Degree(const ConstantDelays& d) const { return n_ * (d.MaxDelay() + 2); }

  // Switches on the ring path (RingDelayRadiusSolver) if the topology is a ring; false otherwise.
  bool UseRingSolver(double rel_tol, bool radius_by_cost) {
    ring_.emplace(topology_, gains_, sigma_);
    if (!ring_->ok()) ring_.reset();
    ring_rel_tol_ = rel_tol;
    ring_radius_by_cost_ = radius_by_cost;
    return ring_.has_value();
  }
  bool ring() const { return ring_.has_value(); }

  // What the ring path did since the last call (winding verdicts, dense fallbacks).
  struct RingStats {
    std::int64_t winding = 0;    // "rho below the threshold" settled by a winding count alone
    std::int64_t fallbacks = 0;  // count unreliable (-1) or Radius not converged: dense instead
    std::int64_t radii = 0;      // Radius calls
  };
  RingStats TakeRingStats() const { return std::exchange(ring_stats_, RingStats{}); }

  // True if Rho is exact without eigenvalues of a large companion (the per-mode reduction).
  bool PerMode(const ConstantDelays& d) const {
    return structured_ && IsUniform(d) && RegularModes() != nullptr;
  }

  Eigen::MatrixXd Companion(const ConstantDelays& d) const {
    const int big_l = d.MaxDelay();
    const int dim = n_ * (big_l + 2);
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(dim, dim);
    const double a_lag = sigma_ * (sigma_ * gains_.k1 - gains_.k2);  // on x_j(t - l)
    const double a_lead = sigma_ * gains_.k2;                        // on x_j(t - l + 1)
    auto add_atom = [&](int i, int j, int l, double c) {
      f(i, n_ * l + j) += c * a_lead;
      f(i, n_ * (l + 1) + j) += c * a_lag;
    };
    for (int i = 0; i < n_; ++i) {
      f(i, i) += 2.0;
      f(i, n_ + i) -= 1.0;
      add_atom(i, i, d.internal[i], -(1.0 + topology_.degree(i)));
      for (const Neighbour& nb : in_[i]) add_atom(i, nb.j, d.channel[nb.channel], 1.0);
    }
    for (int m = 0; m <= big_l; ++m) {
      f.block(Eigen::Index{n_} * (m + 1), Eigen::Index{n_} * m, n_, n_).setIdentity();
    }
    return f;
  }

  // rho of the reduced companion matrix. Two exact shortcuts with the same non-zero spectrum:
  //  - equal internal delays a and equal channel delays b on a regular graph (degree g):
  //    I + D = (1 + g) I and W = V diag(mu) V^T, so det[(z-1)^2 I + q(z) ((1 + g) z^-a I - W z^-b)]
  //    = prod over the eigenvalues mu of W of the scalar (z-1)^2 + q(z) ((1 + g) z^-a - mu z^-b):
  //    per mode a companion of size max(a, b) + 2 (on a ring mu = 2 cos(2 pi s / N));
  //  - otherwise the compact companion, which keeps of agent j only the lags that are read
  //    (CompactCompanion); the lags nobody reads form a nilpotent block of the full companion.
  //  - on the ring path, RingDelayRadiusSolver::Radius where the cost model puts it below the
  //    compact companion's eigenvalues, if it converged.
  double Rho(const ConstantDelays& d) const {
    if (PerMode(d)) return RhoPerMode(d);
    if (ring_ && (!ring_radius_by_cost_ || RingRadiusCost(d) < DenseCost(CompactDimension(d)))) {
      const RingDelayRadius r = ring_->Radius(d, ring_rel_tol_);
      ++ring_stats_.radii;
      if (r.converged) return r.rho;
      ++ring_stats_.fallbacks;
    }
    const Eigen::MatrixXd f = structured_ ? CompactCompanion(d) : Companion(d);
    Eigen::EigenSolver<Eigen::MatrixXd> es(f, /*computeEigenvectors=*/false);
    return es.eigenvalues().cwiseAbs().maxCoeff();
  }

  // The reduced companion on the state [x_j(t+1), x_j(t), ..., x_j(t - D_j)] per agent j, with
  // D_j the largest delay with which x_j is read (by j itself or through a channel j -> i).
  std::vector<int> ReadLags(const ConstantDelays& d) const {
    std::vector<int> lags(n_, 0);
    for (int i = 0; i < n_; ++i) {
      lags[i] = std::max(lags[i], d.internal[i]);
      for (const Neighbour& nb : in_[i]) lags[nb.j] = std::max(lags[nb.j], d.channel[nb.channel]);
    }
    return lags;
  }
  // Dimension of CompactCompanion: sum over agents of (D_j + 2).
  int CompactDimension(const ConstantDelays& d) const {
    int dim = 0;
    for (const int l : ReadLags(d)) dim += l + 2;
    return dim;
  }

  Eigen::MatrixXd CompactCompanion(const ConstantDelays& d) const {
    std::vector<int> offset(n_ + 1, 0);
    const std::vector<int> lags = ReadLags(d);
    for (int j = 0; j < n_; ++j) offset[j + 1] = offset[j] + lags[j] + 2;
    const int dim = offset[n_];
    Eigen::MatrixXd f = Eigen::MatrixXd::Zero(dim, dim);
    const double a_lag = sigma_ * (sigma_ * gains_.k1 - gains_.k2);  // on x_j(t - l)
    const double a_lead = sigma_ * gains_.k2;                        // on x_j(t - l + 1)
    for (int i = 0; i < n_; ++i) {
      const int row = offset[i];
      auto add_atom = [&](int j, int l, double c) {
        f(row, offset[j] + l) += c * a_lead;
        f(row, offset[j] + l + 1) += c * a_lag;
      };
      f(row, row) += 2.0;
      f(row, row + 1) -= 1.0;
      add_atom(i, d.internal[i], -(1.0 + topology_.degree(i)));
      for (const Neighbour& nb : in_[i]) add_atom(nb.j, d.channel[nb.channel], 1.0);
      for (int m = 0; m <= lags[i]; ++m) f(row + m + 1, row + m) = 1.0;
    }
    return f;
  }

  bool IsUniform(const ConstantDelays& d) const {
    for (const int v : d.internal) {
      if (v != d.internal[0]) return false;
    }
    for (const int v : d.channel) {
      if (v != d.channel[0]) return false;
    }
    return true;
  }

  // The distinct adjacency eigenvalues of a regular graph (null if not regular or too large for a
  // dense symmetric eigen-solve to pay off).
  const std::vector<double>* RegularModes() const {
    if (!modes_checked_) {
      modes_checked_ = true;
      bool regular = n_ >= 1 && n_ <= 1024;
      for (int i = 0; i < n_ && regular; ++i) regular = topology_.degree(i) == topology_.degree(0);
      if (regular) {
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(topology_.CalcAdjacency(),
                                                          Eigen::EigenvaluesOnly);
        for (Eigen::Index k = 0; k < es.eigenvalues().size(); ++k) {
          const double mu = es.eigenvalues()[k];
          if (modes_.empty() || mu - modes_.back() > 1e-12 * (1.0 + std::abs(mu))) {
            modes_.push_back(mu);
          }
        }
        has_modes_ = true;
      }
    }
    return has_modes_ ? &modes_ : nullptr;
  }

  double RhoPerMode(const ConstantDelays& d) const {
    const int a = d.internal.empty() ? 0 : d.internal[0];
    const int b = d.channel.empty() ? 0 : d.channel[0];
    const int dim = std::max(a, b) + 2;
    const double a_lag = sigma_ * (sigma_ * gains_.k1 - gains_.k2);
    const double a_lead = sigma_ * gains_.k2;
    const double self = -(1.0 + (n_ > 0 ? topology_.degree(0) : 0));
    double rho = 0.0;
    Eigen::MatrixXd f(dim, dim);
    for (const double mu : *RegularModes()) {
      f.setZero();
      f(0, 0) = 2.0;
      f(0, 1) = -1.0;
      f(0, a) += self * a_lead;
      f(0, a + 1) += self * a_lag;
      if (!d.channel.empty()) {
        f(0, b) += mu * a_lead;
        f(0, b + 1) += mu * a_lag;
      }
      for (int m = 1; m < dim; ++m) f(m, m - 1) = 1.0;
      Eigen::EigenSolver<Eigen::MatrixXd> es(f, false);
      rho = std::max(rho, es.eigenvalues().cwiseAbs().maxCoeff());
    }
    return rho;
  }

  Eigen::VectorXd CharPoly(const ConstantDelays& d) const {
    const int big_l = d.MaxDelay();
    const int deg = n_ * (big_l + 2);
    const int m = deg + 1;
    const std::vector<Complex>& w = Twiddles(m);  // w[k] = exp(2 pi i k / m)
    dets_.resize(m);
    a_.resize(static_cast<std::size_t>(n_) * n_);
    const double c0 = sigma_ * (sigma_ * gains_.k1 - gains_.k2), c1 = sigma_ * gains_.k2;
    // det at w^k for k <= m/2; the rest are conjugates (real coefficients). Indices into w are
    // advanced incrementally (no integer division in the inner loops).
    inv_pow_.resize(big_l + 1);
    for (int k = 0; k <= m / 2; ++k) {
      const Complex z = w[k];
      for (int tau = 0, idx = 0; tau <= big_l; ++tau) {
        inv_pow_[tau] = std::conj(w[idx]);  // z^-tau
        idx += k;
        if (idx >= m) idx -= m;
      }
      const Complex zm1 = z - 1.0;
      const Complex diag = zm1 * zm1;
      const Complex q = c0 + c1 * z;
      std::fill(a_.begin(), a_.end(), Complex(0.0));
      for (int i = 0; i < n_; ++i) {
        a_[i * n_ + i] = diag + q * (1.0 + topology_.degree(i)) * inv_pow_[d.internal[i]];
        for (const Neighbour& nb : in_[i]) a_[i * n_ + nb.j] -= q * inv_pow_[d.channel[nb.channel]];
      }
      dets_[k] = SmallDeterminant(a_.data(), n_) * w[(k * n_ * big_l) % m];
    }
    // Inverse DFT with the conjugate symmetry: c_p = (1/m) [D_0 + 2 Re sum_{0<k<m/2} D_k w^{-kp}
    // (+ D_{m/2} w^{-p m/2} if m is even)].
    Eigen::VectorXd coeffs(m);
    const int half = (m - 1) / 2;
    for (int p = 0; p < m; ++p) {
      double s = dets_[0].real();
      for (int k = 1, idx = p; k <= half; ++k) {
        const Complex& wk = w[idx];  // w^(kp); Re(D conj(w)) = Re D Re w + Im D Im w
        s += 2.0 * (dets_[k].real() * wk.real() + dets_[k].imag() * wk.imag());
        idx += p;
        if (idx >= m) idx -= m;
      }
      if (m % 2 == 0) s += (dets_[m / 2] * std::conj(w[(m / 2 * p) % m])).real();
      coeffs[p] = s / m;
    }
    return coeffs;
  }

  // The exact rho if it may be >= r; -1 if certified below r. On the ring path (beyond the
  // Schur–Cohn degrees and the per-mode reduction) "below r" may rest on a winding count of
  // RingDelayRadiusSolver instead (counted in the ring stats: not a proof).
  double RhoIfAtLeast(const ConstantDelays& d, double r) const {
    if (Degree(d) <= kFastDegreeLimit) {
      const Eigen::VectorXd c = CharPoly(d);
      // A well-formed monic polynomial is required for the certificate to be meaningful.
      if (std::abs(c[c.size() - 1] - 1.0) < 1e-9 && IsSchurStable(c, r * (1.0 - kCertifyMargin))) {
        return -1.0;
      }
    } else if (ring_ && !PerMode(d)) {
      const int outside = ring_->CountOutside(d, r);
      if (outside == 0) {
        ++ring_stats_.winding;
        return -1.0;
      }
      if (outside < 0) ++ring_stats_.fallbacks;  // then Rho decides
    }
    const double rho = Rho(d);
    return rho >= r ? rho : -1.0;
  }

  static double DenseCost(int dim) { return 25.0 * Power(dim, 3); }
  // One winding count of the ring solver for a compact characteristic degree (see the constants).
  double RingCountCost(int degree) const {
    return kRingEvalsPerInterval * std::max(256, 2 * degree) * n_ * kRingFlopsPerAgentEval;
  }
  double RingRadiusCost(const ConstantDelays& d) const {
    return kRingCountsPerRadius * RingCountCost(CompactDimension(d));
  }

  // Rough flop estimate of one RhoIfAtLeast call (for the sampling budget).
  double Cost(int degree) const {
    if (ring_ && degree > kFastDegreeLimit) return RingCountCost(degree);
    if (degree <= kFastDegreeLimit) {
      const double m = degree + 1;
      return 0.5 * m * (8.0 * n_ * n_ * n_ + 16.0 * n_ * n_) + 8.0 * m * m + 4.0 * degree * degree;
    }
    return 25.0 * Power(degree, 3);
  }

 private:
  const Topology& topology_;
  Gains gains_;
  double sigma_;
  int n_;
  bool structured_;
  std::vector<std::vector<Neighbour>> in_;
  mutable bool modes_checked_ = false;
  mutable bool has_modes_ = false;
  mutable std::vector<double> modes_;
  std::optional<RingDelayRadiusSolver> ring_;
  double ring_rel_tol_ = 1e-10;
  bool ring_radius_by_cost_ = true;
  mutable RingStats ring_stats_;

  const std::vector<Complex>& Twiddles(int m) const {
    if (static_cast<int>(twiddles_.size()) <= m) twiddles_.resize(m + 1);
    std::vector<Complex>& w = twiddles_[m];
    if (w.empty()) {
      w.resize(m);
      for (int k = 0; k < m; ++k) w[k] = std::polar(1.0, 2.0 * std::numbers::pi * k / m);
    }
    return w;
  }
  // Scratch space and caches (an Evaluator is not shared between threads).
  mutable std::vector<std::vector<Complex>> twiddles_;
  mutable std::vector<Complex> dets_;
  mutable std::vector<Complex> a_;
  mutable std::vector<Complex> inv_pow_;
};

// Delay slots: slot s < N is the internal delay of agent s, slot N + c the channel c.
class SlotSpace {
 public:
  SlotSpace(const Topology& topology, DelayClass cls,
            const std::vector<std::vector<int>>& automorphisms)
      : topology_(topology), n_(topology.num_agents()), channels_(2 * topology.num_edges()) {
    if (cls != DelayClass::kChannel) {
      for (int i = 0; i < n_; ++i) slots_.push_back(i);
    }
    if (cls != DelayClass::kInternal) {
      for (int c = 0; c < channels_; ++c) slots_.push_back(n_ + c);
    }
    std::vector<int> pos(n_ + channels_, -1);
    for (int k = 0; k < size(); ++k) pos[slots_[k]] = k;
    // Edge lookup for mapping channels.
    std::vector<int> edge_of(static_cast<std::size_t>(n_) * n_, -1);
    for (int e = 0; e < topology.num_edges(); ++e) {
      const Edge& ed = topology.edges()[e];
      edge_of[ed.i * n_ + ed.j] = e;
      edge_of[ed.j * n_ + ed.i] = e;
    }
    for (const std::vector<int>& perm : automorphisms) {
      std::vector<int> map(size());
      for (int k = 0; k < size(); ++k) {
        const int s = slots_[k];
        int image;
        if (s < n_) {
          image = perm[s];
        } else {
          const int c = s - n_;
          const Edge& ed = topology.edges()[c / 2];
          const int from = (c % 2 == 0) ? std::min(ed.i, ed.j) : std::max(ed.i, ed.j);
          const int to = (c % 2 == 0) ? std::max(ed.i, ed.j) : std::min(ed.i, ed.j);
          const int pf = perm[from], pt = perm[to];
          image = n_ + Topology::ChannelId(edge_of[pf * n_ + pt], pf, pt);
        }
        map[k] = pos[image];
      }
      maps_.push_back(std::move(map));
    }
    for (const auto& map : maps_) {
      std::vector<char> seen(size(), 0);
      int cycles = 0;
      for (int k = 0; k < size(); ++k) {
        if (seen[k]) continue;
        ++cycles;
        for (int x = k; !seen[x]; x = map[x]) seen[x] = 1;
      }
      cycles_.push_back(cycles);
    }
  }

  int size() const { return static_cast<int>(slots_.size()); }
  int group_order() const { return static_cast<int>(maps_.size()); }

  // True if `a` is lexicographically least among its images.
  bool IsCanonical(const std::vector<int>& a, std::vector<int>* scratch) const {
    scratch->resize(a.size());
    for (const auto& map : maps_) {
      for (int k = 0; k < size(); ++k) (*scratch)[map[k]] = a[k];
      if (std::lexicographical_compare(scratch->begin(), scratch->end(), a.begin(), a.end())) {
        return false;
      }
    }
    return true;
  }

  std::vector<int> Canonical(const std::vector<int>& a) const {
    std::vector<int> best = a, img(a.size());
    for (const auto& map : maps_) {
      for (int k = 0; k < size(); ++k) img[map[k]] = a[k];
      if (img < best) best = img;
    }
    return best;
  }

  // Number of orbits of {0..tau}^k (Burnside); 0 for tau < 0.
  double Orbits(int tau) const {
    if (tau < 0) return 0.0;
    long double sum = 0.0L;
    for (const int c : cycles_) sum += std::pow(static_cast<long double>(tau + 1), c);
    return static_cast<double>(sum / group_order());
  }

  ConstantDelays ToDelays(const std::vector<int>& a) const {
    ConstantDelays d = ConstantDelays::Zero(topology_);
    ToDelaysInto(a, &d);
    return d;
  }
  // Overwrites the slots of `d` (sized for the topology) with `a`; other delays stay as they are.
  void ToDelaysInto(const std::vector<int>& a, ConstantDelays* d) const {
    for (int k = 0; k < size(); ++k) {
      const int s = slots_[k];
      if (s < n_) {
        d->internal[s] = a[k];
      } else {
        d->channel[s - n_] = a[k];
      }
    }
  }

  int SlotOfAgent(int i) const { return Find(i); }
  int SlotOfChannel(int c) const { return Find(n_ + c); }

 private:
  int Find(int s) const {
    for (int k = 0; k < size(); ++k) {
      if (slots_[k] == s) return k;
    }
    return -1;
  }

  const Topology& topology_;
  int n_;
  int channels_;
  std::vector<int> slots_;
  std::vector<std::vector<int>> maps_;
  std::vector<int> cycles_;
};

std::vector<int> RepresentativeAgents(const Topology& topology, int group_order) {
  const int n = topology.num_agents();
  std::vector<int> out;
  if (n <= 8 || group_order > 1) {
    for (int i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  int hi = 0, lo = 0;
  for (int i = 0; i < n; ++i) {
    if (topology.degree(i) > topology.degree(hi)) hi = i;
    if (topology.degree(i) < topology.degree(lo)) lo = i;
  }
  for (const int i : {0, hi, lo}) {
    if (std::find(out.begin(), out.end(), i) == out.end()) out.push_back(i);
  }
  return out;
}

// The structured families at delay bound tau, as canonical slot assignments (deduplicated).
std::vector<std::vector<int>> StructuredFamilies(const Topology& topology, const SlotSpace& space,
                                                 DelayClass cls, int tau) {
  const int k = space.size();
  std::set<std::vector<int>> out;
  if (k == 0) return {};
  auto add = [&](const std::vector<int>& a) {
    if (*std::max_element(a.begin(), a.end()) == tau) out.insert(space.Canonical(a));
  };
  const std::vector<int> agents = RepresentativeAgents(topology, space.group_order());
  add(std::vector<int>(k, tau));  // uniform
  const bool has_internal = cls != DelayClass::kChannel;
  const bool has_channel = cls != DelayClass::kInternal && topology.num_edges() > 0;
  auto incoming = [&](int i, std::vector<int>* a, int value) {
    const int* ne = topology.neighbour_edges_begin(i);
    const int* nb = topology.neighbours_begin(i);
    for (int q = 0; q < topology.degree(i); ++q) {
      (*a)[space.SlotOfChannel(Topology::ChannelId(ne[q], nb[q], i))] = value;
    }
  };
  auto outgoing = [&](int i, std::vector<int>* a, int value) {
    const int* ne = topology.neighbour_edges_begin(i);
    const int* nb = topology.neighbours_begin(i);
    for (int q = 0; q < topology.degree(i); ++q) {
      (*a)[space.SlotOfChannel(Topology::ChannelId(ne[q], i, nb[q]))] = value;
    }
  };
  if (has_internal) {
    for (const int i : agents) {
      std::vector<int> a(k, 0);
      a[space.SlotOfAgent(i)] = tau;  // one agent delayed
      add(a);
      std::vector<int> b(k, 0);
      for (int j = 0; j < topology.num_agents(); ++j) b[space.SlotOfAgent(j)] = tau;
      b[space.SlotOfAgent(i)] = 0;  // all agents but one
      add(b);
    }
    std::vector<int> even(k, 0);
    for (int j = 0; j < topology.num_agents(); j += 2) even[space.SlotOfAgent(j)] = tau;
    add(even);
  }
  if (has_channel) {
    std::vector<int> all_channels(k, 0);
    for (int c = 0; c < 2 * topology.num_edges(); ++c) all_channels[space.SlotOfChannel(c)] = tau;
    add(all_channels);
    for (const int i : agents) {
      std::vector<int> a(k, 0);
      incoming(i, &a, tau);  // every input of one agent
      add(a);
      std::vector<int> b(k, 0);
      outgoing(i, &b, tau);  // every output of one agent
      add(b);
      if (topology.degree(i) > 0) {
        std::vector<int> c(k, 0);
        const int e = topology.neighbour_edges_begin(i)[0];
        const int j = topology.neighbours_begin(i)[0];
        c[space.SlotOfChannel(Topology::ChannelId(e, j, i))] = tau;  // one channel
        add(c);
        c[space.SlotOfChannel(Topology::ChannelId(e, i, j))] = tau;  // both ways of one link
        add(c);
      }
    }
  }
  if (has_internal && has_channel) {
    std::vector<int> internal_only(k, 0);
    for (int j = 0; j < topology.num_agents(); ++j) internal_only[space.SlotOfAgent(j)] = tau;
    add(internal_only);
    for (const int i : agents) {
      std::vector<int> a(k, 0);
      a[space.SlotOfAgent(i)] = tau;
      incoming(i, &a, tau);  // one agent's internal and input delays
      add(a);
    }
  }
  return {out.begin(), out.end()};
}

}  // namespace

int ConstantDelays::MaxDelay() const {
  int m = 0;
  for (const int v : internal) m = std::max(m, v);
  for (const int v : channel) m = std::max(m, v);
  return m;
}

ConstantDelays ConstantDelays::Zero(const Topology& topology) {
  ConstantDelays d;
  d.internal.assign(topology.num_agents(), 0);
  d.channel.assign(2 * static_cast<std::size_t>(topology.num_edges()), 0);
  return d;
}

Eigen::MatrixXd CalcReducedCompanionMatrix(const Topology& topology, const Gains& gains,
                                           double sigma_s, const ConstantDelays& delays) {
  return Evaluator(topology, gains, sigma_s).Companion(delays);
}

Eigen::VectorXd CalcConstantDelayCharPoly(const Topology& topology, const Gains& gains,
                                          double sigma_s, const ConstantDelays& delays) {
  return Evaluator(topology, gains, sigma_s).CharPoly(delays);
}

bool IsSchurStable(const Eigen::VectorXd& coeffs, double radius) {
  int deg = static_cast<int>(coeffs.size()) - 1;
  while (deg > 0 && coeffs[deg] == 0.0) --deg;
  if (deg < 0 || coeffs[deg] == 0.0) throw std::invalid_argument("IsSchurStable: zero polynomial");
  // q(z) = p(radius z) / (a_d radius^d): monic, and its roots are those of p divided by radius.
  std::vector<double> b(deg + 1), nb(deg + 1);
  double scale = 1.0;
  for (int m = 0; m <= deg; ++m, scale *= radius) b[m] = coeffs[m] * scale;
  const double inv_lead = 1.0 / b[deg];
  for (int m = 0; m <= deg; ++m) b[m] *= inv_lead;
  for (int d = deg; d >= 1; --d) {
    const double b0 = b[0], bd = b[d];
    if (!(std::abs(b0) < std::abs(bd))) return false;
    for (int m = 0; m < d; ++m) nb[m] = bd * b[m + 1] - b0 * b[d - 1 - m];
    const double inv = 1.0 / nb[d - 1];
    for (int m = 0; m < d; ++m) b[m] = nb[m] * inv;
  }
  return true;
}

double CalcConstantDelaySpectralRadius(const Topology& topology, const Gains& gains, double sigma_s,
                                       const ConstantDelays& delays) {
  return Evaluator(topology, gains, sigma_s).Rho(delays);
}

std::vector<std::vector<int>> CalcGraphAutomorphisms(const Topology& topology,
                                                     int max_group_order) {
  const int n = topology.num_agents();
  std::vector<int> identity(n);
  std::iota(identity.begin(), identity.end(), 0);
  std::vector<char> adj(static_cast<std::size_t>(n) * n, 0);
  for (const Edge& e : topology.edges()) adj[e.i * n + e.j] = adj[e.j * n + e.i] = 1;
  // Vertices in breadth-first order (component by component), so that each vertex after the first
  // of its component has an earlier neighbour whose image restricts its candidates.
  std::vector<int> order, anchor(n, -1);
  std::vector<char> seen(n, 0);
  for (int root = 0; root < n; ++root) {
    if (seen[root]) continue;
    seen[root] = 1;
    order.push_back(root);
    for (std::size_t head = order.size() - 1; head < order.size(); ++head) {
      const int v = order[head];
      for (const int* w = topology.neighbours_begin(v); w != topology.neighbours_end(v); ++w) {
        if (!seen[*w]) seen[*w] = 1, anchor[*w] = v, order.push_back(*w);
      }
    }
  }
  std::vector<std::vector<int>> out;
  std::vector<int> image(n, -1);
  std::vector<char> used(n, 0);
  bool overflow = false;
  // Depth-first extension of a partial map that preserves adjacency among the mapped vertices.
  std::function<void(int)> extend = [&](int k) {
    if (overflow) return;
    if (k == n) {
      out.push_back(image);
      overflow = static_cast<int>(out.size()) > max_group_order;
      return;
    }
    const int v = order[k];
    auto try_candidate = [&](int c) {
      if (used[c] || topology.degree(c) != topology.degree(v)) return;
      for (int q = 0; q < k; ++q) {
        const int w = order[q];
        if (adj[v * n + w] != adj[c * n + image[w]]) return;
      }
      image[v] = c, used[c] = 1;
      extend(k + 1);
      image[v] = -1, used[c] = 0;
    };
    if (anchor[v] >= 0) {
      const int a = image[anchor[v]];
      for (const int* c = topology.neighbours_begin(a); c != topology.neighbours_end(a); ++c) {
        try_candidate(*c);
      }
    } else {
      for (int c = 0; c < n; ++c) try_candidate(c);
    }
  };
  extend(0);
  if (overflow) return {identity};
  return out;
}

std::string DelayClassName(DelayClass c) {
  switch (c) {
    case DelayClass::kInternal:
      return "internal";
    case DelayClass::kChannel:
      return "channel";
    case DelayClass::kBoth:
      return "both";
  }
  return "unknown";
}

DelayMarginResult CalcConstantDelayMargin(const Topology& topology, const Gains& gains,
                                          double sigma_s, DelayClass delay_class,
                                          const DelayMarginOptions& options) {
  Evaluator eval(topology, gains, sigma_s, options.use_structure);
  if (options.use_structure && topology.num_agents() >= options.ring_solver_min_agents) {
    eval.UseRingSolver(options.ring_rel_tol, options.ring_radius_by_cost);
  }
  const SlotSpace space(topology, delay_class,
                        CalcGraphAutomorphisms(topology, options.max_group_order));
  const int k = space.size();
  DelayMarginResult result;
  result.delay_class = delay_class;
  result.group_order = space.group_order();
  result.proven = true;
  const int n = topology.num_agents();

  for (int tau = 0; tau <= options.tau_cap; ++tau) {
    TauVerdict v;
    v.tau = tau;
    v.raw_assignments = static_cast<double>(std::pow(static_cast<long double>(tau + 1), k) -
                                            std::pow(static_cast<long double>(tau), k));
    v.canonical_assignments = space.Orbits(tau) - space.Orbits(tau - 1);
    v.worst_rho = -1.0;
    std::vector<int> worst_slots;
    auto consider = [&](const std::vector<int>& a, double rho) {
      if (rho > v.worst_rho) {
        v.worst_rho = rho;
        worst_slots = a;
      }
    };
    // 1. Structured families, exact eigenvalues. On the ring path only their largest rho is
    // computed: the per-mode ones first, then each other family only if a winding count puts
    // eigenvalues outside the largest so far (the same maximum, a Radius per improvement).
    const std::vector<std::vector<int>> families =
        StructuredFamilies(topology, space, delay_class, tau);
    for (const bool per_mode_pass : {true, false}) {
      for (const std::vector<int>& a : families) {
        const ConstantDelays d = space.ToDelays(a);
        if (eval.ring() && eval.PerMode(d) != per_mode_pass) continue;
        if (!eval.ring() && !per_mode_pass) continue;
        const double rho = eval.ring() && !per_mode_pass && v.worst_rho >= 0.0
                               ? eval.RhoIfAtLeast(d, v.worst_rho)
                               : eval.Rho(d);
        ++v.evaluated;
        v.worst_structured_rho = std::max(v.worst_structured_rho, rho);
        consider(a, rho);
      }
    }
    if (k == 0 && tau == 0) {  // the delay-free system, no slots to vary
      const std::vector<int> none;
      const double rho = eval.Rho(space.ToDelays(none));
      ++v.evaluated;
      v.worst_structured_rho = rho;
      consider(none, rho);
    }
    bool unstable = v.worst_rho >= 1.0;
    if (unstable) v.method = "structured";
    // Threshold for "interesting": 1 until an unstable assignment is known, then the worst so far.
    auto threshold = [&] { return unstable ? v.worst_rho : 1.0; };
    ConstantDelays scratch_delays = ConstantDelays::Zero(topology);
    auto check = [&](const std::vector<int>& a) {
      space.ToDelaysInto(a, &scratch_delays);
      const double rho = eval.RhoIfAtLeast(scratch_delays, threshold());
      ++v.evaluated;
      if (rho >= 0.0) {
        if (!unstable) v.method = v.method.empty() ? "exhaustive" : v.method;
        unstable = true;
        consider(a, rho);
      }
    };
    Evaluator::RingStats ring_stats = eval.TakeRingStats();
    const bool affordable = k > 0 && v.canonical_assignments <= options.exhaustive_budget &&
                            v.raw_assignments <= options.raw_factor * options.exhaustive_budget;
    if (k > 0 && affordable) {
      // 2. Every canonical assignment with max delay exactly tau (odometer over {0..tau}^k).
      std::vector<int> a(k, 0), scratch;
      while (true) {
        if (*std::max_element(a.begin(), a.end()) == tau && space.IsCanonical(a, &scratch)) {
          check(a);
        }
        int pos = k - 1;
        while (pos >= 0 && a[pos] == tau) a[pos--] = 0;
        if (pos < 0) break;
        ++a[pos];
      }
      if (v.method.empty()) v.method = "exhaustive";
      // Assignments ruled out by a winding count alone: checked, but not proven.
      const Evaluator::RingStats enumerated = eval.TakeRingStats();
      ring_stats.winding += enumerated.winding;
      ring_stats.fallbacks += enumerated.fallbacks;
      ring_stats.radii += enumerated.radii;
      if (enumerated.winding > 0 && v.method == "exhaustive") v.method = "winding";
      if (enumerated.winding > 0 && !unstable) result.proven = false;
      v.worst_is_global = unstable && enumerated.winding == 0;
    } else if (k > 0) {
      // 3. Over budget: seeded random assignments, then coordinate ascent from the worst known.
      const bool found_by_structure = unstable;
      const double cost = eval.Cost(n * (tau + 2));
      const int samples = static_cast<int>(std::clamp(options.sample_work_budget / cost,
                                                      static_cast<double>(options.min_samples),
                                                      static_cast<double>(options.max_samples)));
      const StepKey key =
          MakeStepKey(options.seed ^ (static_cast<std::uint64_t>(delay_class) << 48), tau);
      std::vector<int> a(k);
      for (int s = 0; s < samples; ++s) {
        int top = 0;
        for (int q = 0; q < k; ++q) {
          a[q] =
              ToIndex(Draw(key, DrawStream::kMonteCarlo, (static_cast<std::uint64_t>(s) << 20) | q),
                      tau + 1);
          top = std::max(top, a[q]);
        }
        if (top < tau) {
          a[ToIndex(
              Draw(key, DrawStream::kMonteCarlo, (static_cast<std::uint64_t>(s) << 20) | 0xFFFFF),
              k)] = tau;
        }
        check(a);
      }
      // Coordinate ascent on the exact rho from the worst assignment found so far: each pass tries
      // every value of every slot and keeps improvements, while the work (structured families,
      // samples and ascent) stays within twice the sampling budget.
      // A candidate counts only if it beats the current worst: RhoIfAtLeast (exact, or a
      // winding count on the ring path, then Radius).
      const double eig_cost = eval.ring() ? cost : 25.0 * Power(n * (tau + 2), 3);
      double work = samples * cost + static_cast<double>(v.evaluated - samples) * eig_cost;
      std::vector<int> cur = worst_slots;
      double cur_rho = v.worst_rho;
      bool improved = !cur.empty();
      for (int pass = 0; improved && pass < 4; ++pass) {
        improved = false;
        for (int q = 0; q < k; ++q) {
          for (int val = 0; val <= tau && work + eig_cost <= 2.0 * options.sample_work_budget;
               ++val) {
            if (val == cur[q]) continue;
            std::vector<int> cand = cur;
            cand[q] = val;
            if (*std::max_element(cand.begin(), cand.end()) != tau) continue;
            const double rho = eval.RhoIfAtLeast(space.ToDelays(cand), cur_rho);
            work += eig_cost;
            ++v.evaluated;
            if (rho > cur_rho) cur = cand, cur_rho = rho, improved = true;
          }
        }
      }
      if (cur_rho > v.worst_rho) consider(cur, cur_rho);
      if (v.worst_rho >= 1.0) unstable = true;
      v.method = found_by_structure ? "structured" : "sampled";
      result.proven = result.proven && unstable;  // a sampled stable verdict is not a proof
    }
    if (v.method.empty()) v.method = "exhaustive";
    const Evaluator::RingStats rest = eval.TakeRingStats();
    v.winding_verdicts = ring_stats.winding + rest.winding;
    v.ring_fallbacks = ring_stats.fallbacks + rest.fallbacks;
    v.ring_radii = ring_stats.radii + rest.radii;
    v.stable = !unstable;
    if (!worst_slots.empty() || k == 0) v.worst = space.ToDelays(worst_slots);
    if (options.progress) {
      std::ostringstream os;
      os << "constant-delay " << DelayClassName(delay_class) << " tau=" << tau << ": "
         << (v.stable ? "stable" : "UNSTABLE") << " (" << v.method << ", " << v.evaluated
         << " evaluated, worst rho " << v.worst_rho << ")";
      options.progress(os.str());
    }
    result.per_tau.push_back(v);
    if (!v.stable) {
      result.margin = tau - 1;
      result.deciding_method = v.method;
      result.worst_rho_at_next = v.worst_rho;
      result.worst_at_next = v.worst;
      return result;
    }
  }
  const TauVerdict& last = result.per_tau.back();
  result.margin = options.tau_cap;
  result.cap_hit = true;
  result.deciding_method = last.method;
  result.worst_rho_at_next = last.worst_rho;
  result.worst_at_next = last.worst;
  return result;
}

}  // namespace skein::core

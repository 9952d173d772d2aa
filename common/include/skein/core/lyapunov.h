#pragma once
/// @file
/// The top Lyapunov exponent of delta(t+1) = Phi(t) delta(t) (Eq. 19) by seeded Monte Carlo with a
/// 95% confidence interval per tau_m, and a matrix-free product with Phi(t).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "skein/core/mean_square.h"
#include "skein/core/network_process.h"
#include "skein/core/swarm_spec.h"
#include "skein/core/topology.h"

namespace skein::core {

/// y = Phi(r) x for every column of x (x and y are n x c, n = 2N(tau_m+1), and must not alias),
/// without forming Phi: the same matrix as CalcErrorSystemMatrix (Eq. 14, degree term on the
/// internal delay) in O(c (n + |atoms|)).
void ApplyErrorSystem(const Topology& topology, const Gains& gains, double sigma_s, int tau_m,
                      const NetworkRealization& r, const Eigen::MatrixXd& x, Eigen::MatrixXd* y);

/// A unit vector in R^n, isotropic (normalised Gaussian by Box–Muller), a pure function of `seed`.
Eigen::VectorXd RandomUnitVector(int n, std::uint64_t seed);

/// The Monte Carlo estimate at one tau_m. Each run r propagates a random unit vector through
/// `steps` products with Phi(t) drawn by NetworkProcess (its own seed), renormalising every step:
/// @f[ \hat\gamma_r = \frac{1}{T}\sum_{t=1}^{T}\log\frac{\|x_t\|}{\|x_{t-1}\|}, \qquad
///     \hat\gamma = \operatorname{mean}_r\hat\gamma_r, \quad
///     \mathrm{ci95} = 1.96\,\operatorname{std}_r(\hat\gamma_r)/\sqrt{R}. @f]
/// Units: natural log per step (divide by sigma for per second). Jensen gives
/// gamma <= log(rho(T)) / 2, so almost-sure stability (gamma < 0) outlasts mean-square stability.
struct LyapunovEstimate {
  int tau_m = 0;
  double exponent = 0.0;
  double ci95 = 0.0;
  int runs = 0;
  std::int64_t steps = 0;
};

/// Estimates the exponent for `spec` as given (its delay laws and tau_m). Run r uses the seed
/// Draw(MakeStepKey(seed, tau_m), kMonteCarlo, r). The runs are an ensemble spread over `threads`
/// threads (0: one per core; run r on thread r mod threads); each run's exponent is computed by
/// the same code whatever the thread, and the mean and CI sum them in run order, so the result is
/// bit-identical for every thread count.
LyapunovEstimate EstimateLyapunovExponent(
    const SwarmSpec& spec, const Topology& topology, int runs, std::int64_t steps,
    std::uint64_t seed, const std::function<void(const std::string&)>& progress = {},
    int threads = 0);

struct LyapunovOptions {
  int runs = 32;
  std::int64_t steps = 20000;
  std::uint64_t seed = 1;
  int tau_cap = 12;
  ScanDelayLaws laws = ScanDelayLaws::kAllUniform;
  /// Stop after the first tau_m whose exponent is positive.
  bool stop_when_positive = true;
  std::function<void(const std::string&)> progress;  ///< may be called from any worker thread
  int threads = 0;  ///< Monte Carlo threads (0: one per core); the result does not depend on it
};

/// Estimates for tau_m = MinScanTau, ..., options.tau_cap (scan delay laws as in mean_square.h).
std::vector<LyapunovEstimate> ScanLyapunov(const SwarmSpec& spec, const Topology& topology,
                                           const LyapunovOptions& options = {});

}  // namespace skein::core

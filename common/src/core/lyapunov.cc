#include "skein/core/lyapunov.h"

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

#include "skein/core/random.h"
#include "skein/core/worker_pool.h"

namespace skein::core {

void ApplyErrorSystem(const Topology& topology, const Gains& gains, double sigma_s, int tau_m,
                      const NetworkRealization& r, const Eigen::MatrixXd& x, Eigen::MatrixXd* y) {
  const int n = topology.num_agents();
  const int block = 2 * n;
  const Eigen::Index dim = static_cast<Eigen::Index>(block) * (tau_m + 1);
  y->resize(dim, x.cols());
  const double gk1 = sigma_s * gains.k1, gk2 = sigma_s * gains.k2;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const double* xc = x.col(c).data();
    double* yc = y->col(c).data();
    // History shift: delta(t - l) moves to slot l + 1.
    for (Eigen::Index k = block; k < dim; ++k) yc[k] = xc[k - block];
    for (int i = 0; i < n; ++i) {
      const int row = 2 * i;
      yc[row] = xc[row] + sigma_s * xc[row + 1];
      double s = 0.0;  // sum_j w_ij K delta_j(t - tau_ji) - (1 + d_i) K delta_i(t - tau_ii)
      int alive_degree = 0;
      const int* nb = topology.neighbours_begin(i);
      const int* ne = topology.neighbour_edges_begin(i);
      for (int k = 0; k < topology.degree(i); ++k) {
        if (!r.link_alive[ne[k]]) continue;
        ++alive_degree;
        const int col = block * r.channel_delay[Topology::ChannelId(ne[k], nb[k], i)] + 2 * nb[k];
        s += gk1 * xc[col] + gk2 * xc[col + 1];
      }
      const int col = block * r.internal_delay[i] + 2 * i;
      s -= (1.0 + alive_degree) * (gk1 * xc[col] + gk2 * xc[col + 1]);
      yc[row + 1] = xc[row + 1] + s;
    }
  }
}

Eigen::VectorXd RandomUnitVector(int n, std::uint64_t seed) {
  constexpr double kTwoPi = 6.283185307179586476925286766559;
  const StepKey key = MakeStepKey(seed, -1);
  Eigen::VectorXd v(n);
  for (int k = 0; k < n; ++k) {
    // Box–Muller; 1 - u keeps the logarithm finite.
    const double u1 =
        1.0 - ToUnit(Draw(key, DrawStream::kMonteCarlo, 2 * static_cast<std::uint64_t>(k)));
    const double u2 =
        ToUnit(Draw(key, DrawStream::kMonteCarlo, 2 * static_cast<std::uint64_t>(k) + 1));
    v[k] = std::sqrt(-2.0 * std::log(u1)) * std::cos(kTwoPi * u2);
  }
  return v / v.norm();
}

namespace {

// The exponent of one run: propagate a random unit vector through `steps` products with Phi(t).
double RunLyapunov(const SwarmSpec& spec, const Topology& topology, std::int64_t steps,
                   std::uint64_t run_seed) {
  const int tau_m = spec.tau_m();
  const int dim = 2 * topology.num_agents() * (tau_m + 1);
  NetworkRealization r;
  Eigen::MatrixXd x(dim, 1), y(dim, 1);
  NetworkProcess net(spec, topology, run_seed);
  x.col(0) = RandomUnitVector(dim, run_seed);
  double log_growth = 0.0;
  for (std::int64_t t = 0; t < steps; ++t) {
    net.Draw(t, &r);
    ApplyErrorSystem(topology, spec.gains, spec.sigma_s, tau_m, r, x, &y);
    const double norm = y.norm();
    log_growth += std::log(norm);
    x.swap(y);
    x /= norm;
  }
  return log_growth / static_cast<double>(steps);
}

}  // namespace

LyapunovEstimate EstimateLyapunovExponent(const SwarmSpec& spec, const Topology& topology, int runs,
                                          std::int64_t steps, std::uint64_t seed,
                                          const std::function<void(const std::string&)>& progress,
                                          int threads) {
  const int tau_m = spec.tau_m();
  LyapunovEstimate est;
  est.tau_m = tau_m;
  est.runs = runs;
  est.steps = steps;
  std::vector<double> per_run(static_cast<std::size_t>(std::max(runs, 0)));
  const StepKey run_key = MakeStepKey(seed, tau_m);
  std::mutex progress_mutex;
  int done = 0;
  const int workers = std::max(1, std::min(ResolveThreads(threads), runs));
  WorkerPool pool(workers);
  pool.Run([&](int k) {
    for (int run = k; run < runs; run += workers) {
      const std::uint64_t run_seed =
          Draw(run_key, DrawStream::kMonteCarlo, static_cast<std::uint64_t>(run));
      per_run[run] = RunLyapunov(spec, topology, steps, run_seed);
      if (!progress) continue;
      const std::lock_guard<std::mutex> lock(progress_mutex);
      ++done;
      if (runs <= 16 || done % std::max(1, runs / 8) == 0 || done == runs) {
        std::ostringstream os;
        os << "lyapunov tau_m=" << tau_m << ": run " << done << "/" << runs;
        progress(os.str());
      }
    }
  });
  double mean = 0.0;
  for (const double g : per_run) mean += g;
  mean /= runs;
  double var = 0.0;
  for (const double g : per_run) var += (g - mean) * (g - mean);
  var = runs > 1 ? var / (runs - 1) : 0.0;
  est.exponent = mean;
  est.ci95 = 1.96 * std::sqrt(var) / std::sqrt(static_cast<double>(runs));
  return est;
}

std::vector<LyapunovEstimate> ScanLyapunov(const SwarmSpec& spec, const Topology& topology,
                                           const LyapunovOptions& options) {
  std::vector<LyapunovEstimate> out;
  for (int tau = MinScanTau(spec, options.laws); tau <= options.tau_cap; ++tau) {
    const SwarmSpec s = MakeDelayScanSpec(spec, tau, options.laws);
    out.push_back(EstimateLyapunovExponent(s, topology, options.runs, options.steps, options.seed,
                                           options.progress, options.threads));
    if (options.progress) {
      std::ostringstream os;
      os << "lyapunov tau_m=" << tau << ": exponent " << out.back().exponent << " +- "
         << out.back().ci95 << " per step";
      options.progress(os.str());
    }
    if (options.stop_when_positive && out.back().exponent > 0.0) break;
  }
  return out;
}

}  // namespace skein::core

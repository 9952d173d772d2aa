#include "skein/core/algorithm1.h"

#include <sstream>

#include "skein/core/lyapunov.h"
#include "skein/core/network_process.h"
#include "skein/core/random.h"

namespace skein::core {
namespace {

// ||.||_inf of the top-left 2N x 2N block of Phi(k) ... Phi(1) for k = n and k = n + 1, from
// n + 1 fresh draws. Only the first 2N columns of the product are needed, so they are propagated
// as a 2N-column matrix starting from the identity columns.
void ProductNorms(const SwarmSpec& scan_spec, const Topology& topology, int n, std::uint64_t seed,
                  double* norm_n, double* norm_n1) {
  const int tau_m = scan_spec.tau_m();
  const int block = 2 * topology.num_agents();
  const int dim = block * (tau_m + 1);
  NetworkProcess net(scan_spec, topology, seed);
  NetworkRealization r;
  Eigen::MatrixXd p = Eigen::MatrixXd::Identity(dim, block), q(dim, block);
  for (int i = 1; i <= n + 1; ++i) {
    net.Draw(i - 1, &r);
    ApplyErrorSystem(topology, scan_spec.gains, scan_spec.sigma_s, tau_m, r, p, &q);
    p.swap(q);
    if (i == n) *norm_n = p.topRows(block).cwiseAbs().rowwise().sum().maxCoeff();
  }
  *norm_n1 = p.topRows(block).cwiseAbs().rowwise().sum().maxCoeff();
}

}  // namespace

Algorithm1Run RunAlgorithm1Once(const SwarmSpec& spec, const Topology& topology, std::uint64_t seed,
                                const Algorithm1Options& options) {
  Algorithm1Run run;
  int tau_m = 0;
  int t_counter = 0;
  while (tau_m >= 0) {
    if (tau_m > options.tau_cap) {  // safety cap (not in the paper)
      run.capped = true;
      tau_m = options.tau_cap;
      break;
    }
    ++t_counter;
    const std::uint64_t pass_seed = Draw(MakeStepKey(seed, run.passes), DrawStream::kAlgorithm1,
                                         static_cast<std::uint64_t>(tau_m));
    ++run.passes;
    double norm_n = 0.0, norm_n1 = 0.0;
    ProductNorms(MakeDelayScanSpec(spec, tau_m, options.laws), topology, options.n, pass_seed,
                 &norm_n, &norm_n1);
    if (norm_n1 < norm_n) {
      if (t_counter == 1) {
        ++tau_m;
        t_counter = 0;
      } else {
        break;
      }
    } else {
      --tau_m;
    }
  }
  run.tau_m = tau_m;
  return run;
}

Algorithm1Result RunAlgorithm1(const SwarmSpec& spec, const Topology& topology,
                               const Algorithm1Options& options) {
  Algorithm1Result result;
  result.runs = options.runs;
  result.note =
      "Algorithm 1 as printed is randomised: it compares the norms of two consecutive random "
      "products, so repeated runs return different tau_m; this histogram is not a stability "
      "certificate (see the constant-delay, mean-square and Lyapunov analyses).";
  const StepKey key = MakeStepKey(options.seed, 0);
  for (int k = 0; k < options.runs; ++k) {
    const Algorithm1Run run = RunAlgorithm1Once(
        spec, topology, Draw(key, DrawStream::kAlgorithm1, static_cast<std::uint64_t>(k)), options);
    ++result.histogram[run.tau_m];
    if (run.capped) ++result.cap_hits;
    if (options.progress && (options.runs <= 10 || (k + 1) % (options.runs / 10) == 0)) {
      std::ostringstream os;
      os << "algorithm 1: run " << k + 1 << "/" << options.runs;
      options.progress(os.str());
    }
  }
  return result;
}

}  // namespace skein::core

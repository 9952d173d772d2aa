// Loads a scenario with the installed skein::config and checks, with the installed skein::core,
// that the paper's 4-ring has the Laplacian spectrum {0, 2, 2, 4} (2 - 2 cos(2 pi k / 4)).
#include <cmath>
#include <iostream>

#include "skein/config/load.h"
#include "skein/core/topology.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const skein::core::SwarmSpec spec = skein::config::LoadSwarmSpec(argv[1]);
  const skein::core::Topology topology(spec.num_agents, spec.edges);
  const Eigen::VectorXd shifted = topology.CalcShiftedLaplacianEigenvalues();
  const double want[] = {1.0, 3.0, 3.0, 5.0};  // eigenvalues of I + L
  for (int k = 0; k < 4; ++k) {
    if (std::abs(shifted[k] - want[k]) > 1e-12) {
      std::cerr << "eigenvalue " << k << " is " << shifted[k] << ", expected " << want[k] << '\n';
      return 1;
    }
  }
  std::cout << "skein package ok: " << spec.name << ", N = " << spec.num_agents << '\n';
  return 0;
}

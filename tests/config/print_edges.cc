// skein_print_edges SCENARIO_YAML: prints the base graph the scenario loader builds (its `edges:`
// list or its `topology:` generator), one 0-based edge "i j" per line in the loader's order. The
// topology.peer_numpy_* tests compare this with `bench/peer_numpy.py --print-edges`, an
// independent Python implementation of the generators (tests/config/compare_edges.sh).

#include <iostream>

#include "skein/config/load.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: skein_print_edges SCENARIO_YAML\n";
    return 2;
  }
  try {
    for (const skein::core::Edge& e : skein::config::LoadSwarmSpec(argv[1]).edges) {
      std::cout << e.i << ' ' << e.j << '\n';
    }
  } catch (const skein::config::ConfigError& e) {
    std::cerr << e.what() << '\n';
    return 2;
  }
  return 0;
}

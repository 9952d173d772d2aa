// skein-sim: the reference simulator. Loads a swarm config, runs the hybrid-delay formation
// protocol with counter-based link failures and delays, and writes CSVs and a summary.

#include "common/tools/sim_command.h"

int main(int argc, char** argv) { return skein::tools::SimMain(argc, argv); }

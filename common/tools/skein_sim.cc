// skein-sim: the reference simulator. Loads a swarm config, runs the hybrid-delay formation
// protocol with counter-based link failures and delays, and writes CSVs and a summary.

#include <iostream>

#include "common/tools/sim_command.h"
#include "skein/cli/app.h"

int main(int argc, char** argv) {
  CLI::App app{"Reference simulator of the hybrid-delay formation protocol.", "skein-sim"};
  skein::tools::SimOptions options;
  skein::tools::AddSimOptions(app, &options);
  return skein::cli::RunMain(app, argc, argv,
                             [&] { return skein::tools::RunSim(options, std::cout); });
}

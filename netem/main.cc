// skein-netem: sits between the agents and imposes random link failures and per-link delays,
// seeded and reproducible (the same counter-based draws as skein-sim); also the lockstep clock.
// `skein-netem set CHANGE` reconfigures a running netem.

#include "netem/netem_node.h"

int main(int argc, char** argv) {
  CLI::App app{"Link-failure and delay emulator between skein agents (and the lockstep clock).",
               "skein-netem"};
  skein::netem::NetemOptions options;
  skein::netem::AddNetemOptions(app, &options);
  skein::netem::SetOptions set_options;
  const CLI::App* set = skein::netem::AddSetCommand(app, &set_options);
  return skein::cli::RunMain(app, argc, argv, [&] {
    return set->parsed() ? skein::netem::PublishChange(set_options, options.dds)
                         : skein::netem::RunNetem(options);
  });
}

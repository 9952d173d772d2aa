// skein-netem: sits between the agents and imposes random link failures and per-link delays,
// seeded and reproducible (the same counter-based draws as skein-sim); also the lockstep clock.
// `skein-netem set CHANGE` reconfigures a running netem.

#include "netem/netem_node.h"

int main(int argc, char** argv) { return skein::netem::NetemMain(argc, argv); }

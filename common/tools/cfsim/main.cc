// skein-cfsim: simulated Crazyflies on UDP (one port each) that cflib can connect to and fly.

#include "common/tools/cfsim/cfsim_options.h"

int main(int argc, char** argv) { return skein::cfsim::CfsimMain(argc, argv); }

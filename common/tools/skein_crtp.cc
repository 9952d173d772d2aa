// skein-crtp: Crazyflie CRTP packets to and from hex (high-level commander, generic commander,
// localization, memory).

#include "common/tools/crtp_command.h"

int main(int argc, char** argv) { return skein::tools::CrtpMain(argc, argv); }

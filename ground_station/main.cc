// skein-ground: the headless ground station. Publishes the mission, records every agent's state
// and the link status into an SQLite recording, shows a status line every second, and prints the
// run's summary (the same fields as skein-sim). `skein-ground export` turns a recording into
// skein-sim's CSVs.

#include "ground_station/ground_node.h"

int main(int argc, char** argv) { return skein::ground::GroundMain(argc, argv); }

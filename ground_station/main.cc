// skein-ground: the headless ground station. Publishes the mission, records every agent's state
// and the link status into an SQLite recording, shows a status line every second, and prints the
// run's summary (the same fields as skein-sim). `skein-ground export` turns a recording into
// skein-sim's CSVs.

#include "ground_station/ground_node.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Headless ground station: publishes the mission, records the swarm into SQLite, "
      "prints the summary.",
      "skein-ground"};
  skein::ground::GroundOptions options;
  skein::ground::AddGroundOptions(app, &options);
  skein::ground::ExportOptions export_options;
  const CLI::App* export_cmd = skein::ground::AddExportCommand(app, &export_options);
  return skein::cli::RunMain(app, argc, argv, [&] {
    return export_cmd->parsed() ? skein::ground::RunExport(export_options)
                                : skein::ground::RunGround(options);
  });
}

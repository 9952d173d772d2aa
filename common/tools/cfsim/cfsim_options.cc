#include "common/tools/cfsim/cfsim_options.h"

#include <chrono>
#include <cmath>
#include <sstream>

#include "common/tools/cfsim/udp_server.h"
#include "skein/cli/app.h"
#include "skein/cli/log.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"

namespace skein::cfsim {

void AddCfsimOptions(CLI::App& app, CfsimOptions* o) {
  app.add_option("--count", o->count, "number of simulated Crazyflies")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--base-port", o->base_port, "UDP port of the first drone (drone i: base + i)")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app.add_option("--host", o->host, "IPv4 address to bind")->capture_default_str();
  app.add_option("--initial-positions", o->initial_positions,
                 "start positions 'x,y,z;x,y,z;...' in m, one per drone (default: a grid)");
  app.add_option("--spacing", o->spacing_m, "grid spacing [m]")
      ->check(cli::Positive())
      ->capture_default_str();
  app.add_option("--grid-columns", o->grid_columns, "grid columns along x (0: ceil(sqrt(count)))")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--rate-hz", o->rate_hz, "physics and commander rate [Hz], >= 100")
      ->check(CLI::Range(100.0, 10000.0))
      ->capture_default_str();
  app.add_option("--duration", o->duration_s, "stop after this many seconds (0: until a signal)")
      ->check(cli::NonNegative())
      ->capture_default_str();
  cli::AddStatsJsonOption(app, &o->stats_json);
}

std::vector<Vec3> CalcInitialPositions(const CfsimOptions& o) {
  std::vector<Vec3> positions;
  if (!o.initial_positions.empty()) {
    std::stringstream list(o.initial_positions);
    std::string entry;
    while (std::getline(list, entry, ';')) {
      if (entry.empty()) continue;
      Vec3 p{};
      std::stringstream fields(entry);
      std::string field;
      int n = 0;
      while (std::getline(fields, field, ',')) {
        if (n >= 3) break;
        try {
          std::size_t used = 0;
          p[n] = std::stod(field, &used);
          if (used != field.size() || !std::isfinite(p[n])) throw std::invalid_argument(field);
        } catch (const std::exception&) {
          throw cli::UsageError("--initial-positions: '" + field + "' is not a number");
        }
        ++n;
      }
      if (n != 3 || fields.rdbuf()->in_avail() > 0) {
        throw cli::UsageError("--initial-positions: '" + entry + "' is not x,y,z");
      }
      positions.push_back(p);
    }
    if (positions.size() != static_cast<std::size_t>(o.count)) {
      throw cli::UsageError("--initial-positions gives " + std::to_string(positions.size()) +
                            " positions for --count " + std::to_string(o.count));
    }
    return positions;
  }
  const int columns = o.grid_columns > 0
                          ? o.grid_columns
                          : static_cast<int>(std::ceil(std::sqrt(static_cast<double>(o.count))));
  for (int i = 0; i < o.count; ++i) {
    const int row = i / columns;  // whole rows
    positions.push_back({(i % columns) * o.spacing_m, row * o.spacing_m, 0.0});
  }
  return positions;
}

nlohmann::json StatsToJson(const SimulatedCrazyflie& drone, int port) {
  const auto& s = drone.stats();
  const auto& st = drone.state();
  return {
      {"port", port},
      {"packets", s.packets},
      {"malformed", s.malformed},
      {"unsupported", s.unsupported},
      {"replies", s.replies},
      {"log_data", s.log_data},
      {"setpoints", s.setpoints},
      {"hl_commands", s.hl_commands},
      {"param_writes", s.param_writes},
      {"mem_writes", s.mem_writes},
      {"external_positions", s.external_positions},
      {"watchdog_level_outs", s.watchdog_level_outs},
      {"watchdog_shutdowns", s.watchdog_shutdowns},
      {"commander_mode", std::string(CommanderModeName(drone.commander_mode()))},
      {"time_s", drone.time_s()},
      {"final_pose",
       {{"x_m", st.p_W[0]}, {"y_m", st.p_W[1]}, {"z_m", st.p_W[2]}, {"yaw_rad", st.yaw_rad}}},
  };
}

int RunCfsim(const CfsimOptions& o) {
  const auto positions = CalcInitialPositions(o);
  if (o.base_port + o.count - 1 > 65535) {
    throw cli::UsageError("--base-port + --count exceeds port 65535");
  }
  std::vector<CrazyflieConfig> configs;
  for (const auto& p : positions) {
    CrazyflieConfig c;
    c.initial_p_W = p;
    c.physics_rate_hz = o.rate_hz;
    configs.push_back(c);
  }
  cli::InstallStopHandlers();
  UdpSwarmServer server(o.host, o.base_port, configs);
  spdlog::info("serving {} simulated Crazyflie(s) on udp://{}:{}..{} at {} Hz", o.count, o.host,
               o.base_port, o.base_port + o.count - 1, o.rate_hz);
  const auto start = std::chrono::steady_clock::now();
  server.Run([&] {
    if (cli::StopRequested()) return true;
    if (o.duration_s <= 0.0) return false;
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
           o.duration_s;
  });
  nlohmann::json drones = nlohmann::json::array();
  std::uint64_t malformed = 0;
  for (std::size_t i = 0; i < server.size(); ++i) {
    drones.push_back(StatsToJson(server.drone(i), server.port(i)));
    malformed += server.drone(i).stats().malformed;
  }
  spdlog::info("stopped; {} malformed packet(s), {} send error(s)", malformed,
               server.send_errors());
  if (!o.stats_json.empty()) {
    cli::WriteJsonFile(o.stats_json, {{"drones", drones}, {"send_errors", server.send_errors()}});
  }
  return cli::kExitOk;
}

int CfsimMain(int argc, const char* const* argv) {
  return cli::RunMain<CfsimOptions>(
      argc, argv, "skein-cfsim",
      "Simulated Crazyflies on UDP: enough of the firmware's CRTP protocol for cflib (udp://) to "
      "connect, log, set params, upload trajectories and fly them.",
      &AddCfsimOptions, &RunCfsim);
}

}  // namespace skein::cfsim

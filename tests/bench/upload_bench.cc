// skein-upload-bench: how long the ground station's trajectory upload takes per Crazyflie and for a
// fleet, against the floor of the same number of request/reply round trips (link echo packets of
// the same size) measured in the same run. The drones are skein-cfsim's UdpSwarmServer on a thread
// of this process, over real UDP sockets on 127.0.0.1 (tests/bench/README.md).
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <random>
#include <thread>
#include <vector>

#include "common/tools/cfsim/udp_server.h"
#include "skein/crtp/crazyflie_client.h"
#include "skein/crtp/link_service.h"
#include "skein/crtp/memory.h"
#include "skein/crtp/poly4d.h"

namespace {

using Clock = std::chrono::steady_clock;
using skein::crtp::Packet;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

std::vector<skein::crtp::Poly4dPiece> RandomPieces(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> coef(-1.0f, 1.0f);
  std::vector<skein::crtp::Poly4dPiece> pieces(static_cast<std::size_t>(n));
  for (auto& p : pieces) {
    for (auto* axis : {&p.x, &p.y, &p.z, &p.yaw}) {
      for (float& c : *axis) c = coef(rng);
    }
    p.duration_s = 1.0f;
  }
  return pieces;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1];
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"skein-upload-bench: poly4d trajectory upload per Crazyflie (skein-cfsim over UDP)"};
  int count = 49;
  int pieces = 10;
  int base_port = 19870;
  std::string json_path;
  app.add_option("--count", count, "simulated Crazyflies")
      ->capture_default_str()
      ->check(CLI::Range(1, 200));
  app.add_option("--pieces", pieces, "poly4d pieces per trajectory")
      ->capture_default_str()
      ->check(CLI::Range(1, static_cast<int>(skein::crtp::kMaxPoly4dPieces)));
  app.add_option("--base-port", base_port, "UDP port of the first drone")->capture_default_str();
  app.add_option("--json", json_path, "write the results here");
  CLI11_PARSE(app, argc, argv);
  try {
    skein::cfsim::UdpSwarmServer server(
        "127.0.0.1", base_port,
        std::vector<skein::cfsim::CrazyflieConfig>(static_cast<std::size_t>(count)));
    std::atomic<bool> stop{false};
    std::thread serving([&] { server.Run([&] { return stop.load(); }); });
    const auto bytes = skein::crtp::SerializePoly4d(RandomPieces(pieces, 1));
    // What one upload exchanges: each 24-byte write and read, and the define.
    const std::size_t chunks =
        (bytes.size() + skein::crtp::kMemChunkBytes - 1) / skein::crtp::kMemChunkBytes;
    const std::size_t round_trips = 2 * chunks + 1;
    std::vector<double> upload_ms, echo_ms;
    const auto fleet_start = Clock::now();
    for (int i = 0; i < count; ++i) {
      skein::crtp::CrazyflieClient client(
          skein::crtp::OpenLink("udp://127.0.0.1:" + std::to_string(base_port + i)));
      client.Connect();
      const std::uint8_t mem = client.FindTrajectoryMemory();
      const auto t0 = Clock::now();
      client.WriteMemory(mem, 0, bytes);
      if (client.ReadMemory(mem, 0, bytes.size()) != bytes) {
        std::cerr << "drone " << i + 1 << ": trajectory memory reads back differently\n";
        return 1;
      }
      if (client.SendHighLevel(skein::crtp::DefineTrajectory{
              1, skein::crtp::TrajectoryLocation::kMemory, skein::crtp::TrajectoryType::kPoly4d, 0,
              static_cast<std::uint8_t>(pieces)}) != skein::crtp::kHighLevelOk) {
        std::cerr << "drone " << i + 1 << ": define trajectory refused\n";
        return 1;
      }
      upload_ms.push_back(Ms(Clock::now() - t0));
      // The peer: as many echo round trips, each 29 bytes like a full write.
      auto& link = client.link();
      const std::vector<std::uint8_t> payload(29, 0xA5);
      const Packet echo(skein::crtp::Port::kLinkCtrl, skein::crtp::kLinkEchoChannel, payload);
      const auto e0 = Clock::now();
      for (std::size_t k = 0; k < round_trips; ++k) {
        link.Send(echo);
        while (true) {
          const auto reply = link.Receive(std::chrono::milliseconds(500));
          if (!reply) {
            std::cerr << "drone " << i + 1 << ": no echo\n";
            return 1;
          }
          if (reply->port() == skein::crtp::Port::kLinkCtrl &&
              reply->channel() == skein::crtp::kLinkEchoChannel)
            break;
        }
      }
      echo_ms.push_back(Ms(Clock::now() - e0));
    }
    const double fleet_ms = Ms(Clock::now() - fleet_start);
    stop = true;
    serving.join();
    double upload_total = 0, echo_total = 0;
    for (std::size_t i = 0; i < upload_ms.size(); ++i) {
      upload_total += upload_ms[i];
      echo_total += echo_ms[i];
    }
    const nlohmann::json result = {{"drones", count},
                                   {"pieces", pieces},
                                   {"bytes", bytes.size()},
                                   {"round_trips_per_drone", round_trips},
                                   {"upload_ms_p50", Percentile(upload_ms, 0.5)},
                                   {"upload_ms_max", Percentile(upload_ms, 1.0)},
                                   {"upload_ms_fleet", upload_total},
                                   {"echo_floor_ms_p50", Percentile(echo_ms, 0.5)},
                                   {"upload_over_echo_floor", upload_total / echo_total},
                                   {"wall_ms_with_connects", fleet_ms}};
    std::cout << result.dump(2) << '\n';
    if (!json_path.empty()) std::ofstream(json_path) << result.dump(2) << '\n';
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "skein-upload-bench: " << e.what() << '\n';
    return 1;
  }
}

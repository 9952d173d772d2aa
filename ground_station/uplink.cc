#include "ground_station/uplink.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <utility>

#include "skein/core/vec3.h"
#include "skein/crtp/generic_commander.h"
#include "skein/crtp/high_level_commander.h"
#include "skein/crtp/memory.h"

namespace skein::ground {

using Clock = std::chrono::steady_clock;

struct Uplink::Uav {
  config::CrazyflieRobot robot;
  std::unique_ptr<crtp::CrazyflieClient> client;
  std::uint64_t setpoints = 0;
  std::uint64_t poses = 0;
  double error_sq_sum = 0;
  double error_max = 0;
  std::optional<double> last_error_m;
  Clock::time_point last_pose_received{};
  std::int64_t last_step_sent = -1;
  bool lost = false;
  std::size_t pieces = 0;
  double fit_error_m = 0;
  double upload_s = 0;
  std::string Label() const {
    return fmt::format("UAV {} ({}, {})", robot.agent_id, robot.name, robot.uri);
  }
};

namespace {

bool Inside(const config::RoomBox& box, const core::Vec3& p) {
  for (int k = 0; k < 3; ++k) {
    if (p[k] < box.min_m[k] || p[k] > box.max_m[k]) return false;
  }
  return true;
}

// A full-state setpoint: position with the swarm's velocity and acceleration as feed-forward,
// level attitude, yaw 0 (firmware crtp_commander_generic.c fullStateDecoder).
crtp::FullStateSetpoint FullState(const RoomSetpoint& s) {
  crtp::FullStateSetpoint f;
  for (int k = 0; k < 3; ++k) {
    f.p_m[k] = static_cast<float>(s.p_R[k]);
    f.v_m_s[k] = static_cast<float>(s.v_R[k]);
    f.a_m_s2[k] = static_cast<float>(s.a_R[k]);
  }
  return f;
}

// The planned position of a path at time t (linear between samples, held after the end).
core::Vec3 PathAt(const core::FlightPath& path, double t_s) {
  const auto& s = path.samples;
  if (t_s <= s.front().time_s) return s.front().pos_m;
  if (t_s >= s.back().time_s) return s.back().pos_m;
  const auto it = std::upper_bound(
      s.begin(), s.end(), t_s, [](double t, const core::PathSample& x) { return t < x.time_s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double w = (t_s - a.time_s) / (b.time_s - a.time_s);
  return {a.pos_m[0] + w * (b.pos_m[0] - a.pos_m[0]), a.pos_m[1] + w * (b.pos_m[1] - a.pos_m[1]),
          a.pos_m[2] + w * (b.pos_m[2] - a.pos_m[2])};
}

}  // namespace

Uplink::Uplink(const config::Fleet& fleet, UplinkPlan plan, LinkOpener open_link,
               BroadcastOpener open_broadcast, const crtp::ClientOptions& client_options)
    : fleet_(fleet),
      plan_(std::move(plan)),
      open_link_(open_link ? std::move(open_link)
                           : [](const std::string& uri) { return crtp::OpenLink(uri); }),
      open_broadcast_(
          open_broadcast
              ? std::move(open_broadcast)
              : [](const std::vector<std::string>& uris) { return crtp::OpenBroadcast(uris); }),
      client_options_(client_options) {
  if (plan_.paths.size() != fleet_.robots.size()) {
    throw std::invalid_argument("Uplink: the plan does not match the fleet");
  }
  for (const auto& robot : fleet_.robots) {
    auto uav = std::make_unique<Uav>();
    uav->robot = robot;
    uavs_.push_back(std::move(uav));
  }
}

Uplink::~Uplink() = default;

void Uplink::Connect() {
  for (auto& uav : uavs_) {
    try {
      uav->client =
          std::make_unique<crtp::CrazyflieClient>(open_link_(uav->robot.uri), client_options_);
      uav->client->Connect();
      try {
        uav->client->SetParam("commander.enHighLevel", 1);
      } catch (const std::out_of_range&) {
        // Firmware without the param has the high-level commander on.
      }
      uav->client->StartPoseLog();
    } catch (const std::exception& e) {
      throw crtp::LinkError(uav->Label() + ": " + e.what());
    }
    spdlog::info("{}: connected (protocol {}, {} log and {} param variables)", uav->Label(),
                 uav->client->protocol_version(), uav->client->log_toc().size(),
                 uav->client->param_toc().size());
  }
  // Only radios broadcast for real (one no-ACK transfer reaches every Crazyflie on the channel).
  // A udp:// or sim:// peer answers whoever sent to it last, so a broadcast from another socket
  // would take its downlink away from the link: those get the packet on their own link instead.
  std::vector<std::string> radio_uris;
  for (const auto& uav : uavs_) {
    if (uav->robot.uri.starts_with("radio://")) radio_uris.push_back(uav->robot.uri);
  }
  if (!radio_uris.empty()) broadcaster_ = open_broadcast_(radio_uris);
}

void Uplink::Broadcast(const crtp::Packet& packet) {
  if (broadcaster_) broadcaster_->Broadcast(packet);
  for (auto& uav : uavs_) {
    if (uav->lost || uav->robot.uri.starts_with("radio://")) continue;
    uav->client->Send(packet);
  }
}

void Uplink::Upload(double max_fit_error_m) {
  const double t0 = plan_.timeline.mission_start_s();
  for (std::size_t r = 0; r < uavs_.size(); ++r) {
    Uav& uav = *uavs_[r];
    std::vector<double> t_s;
    std::vector<std::array<double, 3>> p_m;
    for (const auto& s : plan_.paths[r].samples) {
      if (s.time_s < t0 - 1e-9) continue;
      t_s.push_back(s.time_s - t0);
      p_m.push_back(s.pos_m);
    }
    const auto started = Clock::now();
    try {
      const crtp::Poly4dFit fit = crtp::FitPoly4d(t_s, p_m, max_fit_error_m);
      const std::vector<std::uint8_t> bytes = crtp::SerializePoly4d(fit.pieces);
      const std::uint8_t mem = uav.client->FindTrajectoryMemory();
      uav.client->WriteMemory(mem, 0, bytes);
      const std::vector<std::uint8_t> back = uav.client->ReadMemory(mem, 0, bytes.size());
      const auto diff = std::mismatch(bytes.begin(), bytes.end(), back.begin());
      if (diff.first != bytes.end()) {
        throw crtp::LinkError(fmt::format("trajectory memory reads back differently at byte {}",
                                          diff.first - bytes.begin()));
      }
      const std::uint8_t result = uav.client->SendHighLevel(crtp::DefineTrajectory{
          kUploadedTrajectoryId, crtp::TrajectoryLocation::kMemory, crtp::TrajectoryType::kPoly4d,
          0, static_cast<std::uint8_t>(fit.pieces.size())});
      if (result != crtp::kHighLevelOk) {
        throw crtp::LinkError(fmt::format("define trajectory refused (result {})", result));
      }
      uav.pieces = fit.pieces.size();
      uav.fit_error_m = fit.max_error_m;
    } catch (const std::exception& e) {
      throw crtp::LinkError(uav.Label() + ": upload: " + e.what());
    }
    uav.upload_s = std::chrono::duration<double>(Clock::now() - started).count();
    spdlog::info("{}: uploaded {} pieces ({} bytes, fit error {:.4f} m) in {:.3f} s", uav.Label(),
                 uav.pieces, uav.pieces * crtp::kPoly4dPieceBytes, uav.fit_error_m, uav.upload_s);
  }
}

void Uplink::PollAll() {
  for (auto& uav : uavs_) {
    if (uav->lost) continue;
    try {
      uav->client->Poll();
    } catch (const crtp::LinkError& e) {
      spdlog::warn("{}: {}", uav->Label(), e.what());
    }
  }
}

void Uplink::Track(Uav& uav, const core::Vec3& setpoint_R) {
  const auto& pose = uav.client->pose();
  if (!pose || pose->received == uav.last_pose_received) return;
  uav.last_pose_received = pose->received;
  const double e = core::Distance(setpoint_R, pose->p_m);
  ++uav.poses;
  uav.error_sq_sum += e * e;
  uav.error_max = std::max(uav.error_max, e);
  uav.last_error_m = e;
}

std::vector<UavHealth> Uplink::Health(std::int64_t now_ns, const SetpointSource* source) {
  std::vector<UavHealth> health;
  const auto now = Clock::now();
  for (const auto& uav : uavs_) {
    if (uav->lost) continue;
    UavHealth h;
    h.agent_id = uav->robot.agent_id;
    if (source) {
      if (const auto sp = source->At(h.agent_id, now_ns)) {
        h.data_age_s = sp->data_age_s;
        h.setpoint_in_geofence = Inside(fleet_.uplink.geofence, sp->p_R);
      } else if (now_ns > source->start_time_ns()) {
        // No state yet although the mission has started: as old as step 0's instant.
        h.data_age_s = static_cast<double>(now_ns - source->start_time_ns()) * 1e-9;
      }
    }
    h.tracking_error_m = uav->last_error_m;
    h.link_silent_s = std::chrono::duration<double>(now - uav->client->last_heard()).count();
    health.push_back(h);
  }
  return health;
}

SafetyDecision Uplink::Watch(
    double seconds, const UplinkHooks& hooks,
    const std::function<std::optional<core::Vec3>(const Uav&, double)>& target) {
  const auto start = Clock::now();
  const auto end =
      start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
  while (Clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    PollAll();
    const double t = std::chrono::duration<double>(Clock::now() - start).count();
    for (auto& uav : uavs_) {
      if (uav->lost || !target) continue;
      if (const auto p = target(*uav, t)) Track(*uav, *p);
    }
    SafetyDecision d = Supervise(Health(hooks.now_realtime_ns(), nullptr), fleet_.uplink, 0,
                                 hooks.stop_requested(), false);
    if (d.land()) return d;
  }
  return {};
}

SafetyDecision Uplink::TakeOffAndPosition(const UplinkHooks& hooks) {
  const UplinkTimeline& tl = plan_.timeline;
  for (auto& uav : uavs_) {
    const float height =
        static_cast<float>(uav->robot.initial_position_m[2] + fleet_.uplink.takeoff_height_m);
    const std::uint8_t result = uav->client->SendHighLevel(
        crtp::Takeoff2{crtp::kAllGroups, height, 0.0f, false, static_cast<float>(tl.takeoff_s)});
    if (result != crtp::kHighLevelOk) {
      return {LandReason::kUavLost,
              {uav->robot.agent_id},
              fmt::format("{} refused take-off (result {})", uav->Label(), result)};
    }
  }
  if (SafetyDecision d = Watch(tl.takeoff_s, hooks, {}); d.land()) return d;
  for (std::size_t r = 0; r < uavs_.size(); ++r) {
    const core::Vec3& p = plan_.mission_start_R[r];
    const std::uint8_t result = uavs_[r]->client->SendHighLevel(crtp::GoTo2{
        crtp::kAllGroups, false, false, static_cast<float>(p[0]), static_cast<float>(p[1]),
        static_cast<float>(p[2]), 0.0f, static_cast<float>(tl.go_to_s)});
    if (result != crtp::kHighLevelOk) {
      return {LandReason::kUavLost,
              {uavs_[r]->robot.agent_id},
              fmt::format("{} refused go-to (result {})", uavs_[r]->Label(), result)};
    }
  }
  return Watch(tl.go_to_s, hooks, {});
}

SafetyDecision Uplink::Stream(const SetpointSource& source, double t_m_s,
                              const UplinkHooks& hooks) {
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(1.0 / fleet_.uplink.rate_hz));
  auto next = Clock::now() + period;
  std::uint64_t seen = 0;
  while (true) {
    // Every UAV at each tick; and a UAV whose agent has just published a new state at once, so
    // that the newest state reaches the drone without waiting for the tick.
    seen = source.WaitForUpdate(seen, next);
    const bool tick = Clock::now() >= next;
    if (tick) next += period;
    const std::int64_t now_ns = hooks.now_realtime_ns();
    for (std::size_t r = 0; r < uavs_.size(); ++r) {
      Uav& uav = *uavs_[r];
      if (uav.lost) continue;
      const auto sp = source.At(uav.robot.agent_id, now_ns);
      const bool fresh = sp && sp->step != uav.last_step_sent;
      if (!tick && !fresh) continue;
      // Before the agent's first state, hold where the go-to ended.
      const RoomSetpoint setpoint =
          sp ? *sp : RoomSetpoint{plan_.mission_start_R[r], {}, {}, 0, 0, -1};
      if (!Inside(fleet_.uplink.geofence, setpoint.p_R)) continue;  // never sent; supervisor lands
      try {
        uav.client->Send(crtp::EncodeGenericCommand(FullState(setpoint)));
        ++uav.setpoints;
        if (fresh) {
          uav.last_step_sent = sp->step;
          latency_.Add(hooks.now_realtime_ns() - sp->source_time_ns);
        }
      } catch (const crtp::LinkError& e) {
        ++send_errors_;
        spdlog::warn("{}: {}", uav.Label(), e.what());
      }
      uav.client->Poll();
      Track(uav, setpoint.p_R);
    }
    if (!tick) continue;
    SafetyDecision d = Supervise(Health(now_ns, &source), fleet_.uplink, t_m_s,
                                 hooks.stop_requested(), hooks.mission_finished());
    if (d.land()) return d;
  }
}

SafetyDecision Uplink::FlyUploaded(const UplinkHooks& hooks) {
  Broadcast(crtp::EncodeHighLevelCommand(
      crtp::StartTrajectory2{crtp::kAllGroups, false, false, false, kUploadedTrajectoryId, 1.0f}));
  const double t0 = plan_.timeline.mission_start_s();
  const double duration = plan_.paths.front().samples.back().time_s - t0;
  const auto target = [&](const Uav& uav, double t) -> std::optional<core::Vec3> {
    for (std::size_t r = 0; r < uavs_.size(); ++r) {
      if (uavs_[r].get() == &uav) return PathAt(plan_.paths[r], t0 + t);
    }
    return std::nullopt;
  };
  if (SafetyDecision d = Watch(duration, hooks, target); d.land()) return d;
  return {LandReason::kMissionEnd, {}, "the uploaded trajectories are flown"};
}

void Uplink::LandAll(const SafetyDecision& decision, const UplinkHooks& hooks) {
  landing_ = decision;
  if (decision.reason == LandReason::kUavLost) {
    for (auto& uav : uavs_) {
      if (std::find(decision.uavs.begin(), decision.uavs.end(), uav->robot.agent_id) !=
          decision.uavs.end()) {
        uav->lost = true;
        spdlog::error("{} is lost: {}", uav->Label(), decision.message);
      }
    }
  }
  for (auto& uav : uavs_) {
    if (uav->lost) continue;
    try {
      uav->client->Send(crtp::EncodeGenericCommand(crtp::NotifySetpointsStop{0}));
      const float floor = static_cast<float>(uav->robot.initial_position_m[2]);
      uav->client->SendHighLevel(crtp::Land2{crtp::kAllGroups, floor, 0.0f, false,
                                             static_cast<float>(fleet_.uplink.land_duration_s)});
    } catch (const std::exception& e) {
      uav->lost = true;
      spdlog::error("{}: landing command not acknowledged: {}", uav->Label(), e.what());
    }
  }
  UplinkHooks quiet = hooks;
  quiet.stop_requested = [] { return false; };  // a second Ctrl-C must not abort the landing
  Watch(fleet_.uplink.land_duration_s + 0.5, quiet, {});
}

UplinkReport Uplink::Report() const {
  UplinkReport report;
  report.landing = landing_;
  report.send_errors = send_errors_;
  report.latency_p50_ms = latency_.Percentile(0.5) * 1e-6;
  report.latency_p99_ms = latency_.Percentile(0.99) * 1e-6;
  for (const auto& uav : uavs_) {
    UavReport u;
    u.agent_id = uav->robot.agent_id;
    u.name = uav->robot.name;
    u.uri = uav->robot.uri;
    u.setpoints = uav->setpoints;
    u.poses = uav->poses;
    u.tracking_rms_m =
        uav->poses ? std::sqrt(uav->error_sq_sum / static_cast<double>(uav->poses)) : 0;
    u.tracking_max_m = uav->error_max;
    u.lost = uav->lost;
    if (uav->client) u.final_pose = uav->client->pose();
    u.pieces = uav->pieces;
    u.fit_error_m = uav->fit_error_m;
    u.upload_s = uav->upload_s;
    report.uavs.push_back(u);
  }
  return report;
}

}  // namespace skein::ground

#include "ground_station/uplink_run.h"

#include <spdlog/spdlog.h>

#include "skein/cli/clock.h"
#include "skein/cli/stop.h"
#include "skein/config/crazyflies.h"

namespace skein::ground {

UplinkRun::UplinkRun(const std::string& fleet_path, UplinkMode mode, double fit_error_m,
                     const core::SwarmSpec& spec, LinkOpener open_link,
                     BroadcastOpener open_broadcast)
    : spec_(spec), mode_(mode) {
  const config::Fleet fleet = config::LoadFleet(fleet_path);
  UplinkPlan plan = PlanUplink(spec, fleet);
  if (const auto violation = CheckUplinkPlan(plan, fleet.uplink)) {
    throw PlanRefused("flight plan refused, nothing sent: " + violation->message);
  }
  spdlog::info(
      "flight plan checked: {} UAVs, take-off {} s, go-to {} s, mission {} s, within "
      "the geofence, v_max {} m/s, a_max {} m/s^2, separation {} m",
      fleet.robots.size(), plan.timeline.takeoff_s, plan.timeline.go_to_s,
      static_cast<double>(spec.steps) * spec.sigma_s, fleet.uplink.v_max_mps,
      fleet.uplink.a_max_mps2, fleet.uplink.min_separation_m);
  source_ = std::make_unique<SetpointSource>(spec.num_agents, spec.sigma_s, 0, fleet.uplink);
  uplink_ = std::make_unique<Uplink>(fleet, std::move(plan), std::move(open_link),
                                     std::move(open_broadcast));
  uplink_->Connect();
  if (mode_ == UplinkMode::kUpload) uplink_->Upload(fit_error_m);
}

UplinkRun::~UplinkRun() {
  if (thread_.joinable()) {
    mission_over_ = true;
    thread_.join();
  } else if (airborne_) {
    try {
      uplink_->LandAll(
          {LandReason::kInterrupted, {}, "the ground station stopped before the mission"}, Hooks());
    } catch (const std::exception& e) {
      spdlog::error("uplink: landing failed: {}", e.what());
    }
  }
}

UplinkHooks UplinkRun::Hooks() {
  return {[] { return cli::StopRequested(); }, [this] { return mission_over_.load(); },
          [] { return cli::NowRealtimeNs(); }};
}

bool UplinkRun::TakeOffAndPosition() {
  airborne_ = true;
  const SafetyDecision d = uplink_->TakeOffAndPosition(Hooks());
  if (!d.land()) return true;
  airborne_ = false;
  spdlog::error("uplink: landing before the mission: {}", d.message);
  uplink_->LandAll(d, Hooks());
  landed_ = true;
  return false;
}

void UplinkRun::Start(std::int64_t start_time_ns) {
  if (landed_) return;
  source_->set_start_time_ns(start_time_ns);
  airborne_ = false;  // the thread lands the fleet from here on
  thread_ = std::thread([this, start_time_ns] {
    SafetyDecision d;
    try {
      if (mode_ == UplinkMode::kStream) {
        d = uplink_->Stream(*source_, spec_.delays.t_m_s, Hooks());
      } else {
        // The uploaded trajectories start with the mission.
        cli::SleepUntilMonotonic(cli::NowMonotonicNs() + (start_time_ns - cli::NowRealtimeNs()));
        d = uplink_->FlyUploaded(Hooks());
      }
    } catch (const std::exception& e) {
      d = {LandReason::kUavLost, {}, std::string("uplink failed: ") + e.what()};
    }
    if (d.reason != LandReason::kMissionEnd)
      spdlog::error("uplink: landing: {}", d.message);
    else
      spdlog::info("uplink: landing: {}", d.message);
    uplink_->LandAll(d, Hooks());
  });
}

void UplinkRun::OnState(const dds::StateReport& s) {
  source_->Update(s.agent_id, s.step, s.state, s.source_time_ns);
}

UplinkReport UplinkRun::Finish() {
  mission_over_ = true;
  if (thread_.joinable()) thread_.join();
  return uplink_->Report();
}

nlohmann::json UplinkRun::ReportToJson(const UplinkReport& r) {
  nlohmann::json uavs = nlohmann::json::array();
  for (const UavReport& u : r.uavs) {
    nlohmann::json j = {{"agent", u.agent_id},
                        {"name", u.name},
                        {"uri", u.uri},
                        {"setpoints", u.setpoints},
                        {"poses", u.poses},
                        {"tracking_rms_m", u.tracking_rms_m},
                        {"tracking_max_m", u.tracking_max_m},
                        {"lost", u.lost}};
    if (u.final_pose) j["final_pose_m"] = u.final_pose->p_m;
    if (u.pieces > 0) {
      j["pieces"] = u.pieces;
      j["fit_error_m"] = u.fit_error_m;
      j["upload_s"] = u.upload_s;
    }
    uavs.push_back(j);
  }
  return {{"landing", LandReasonName(r.landing.reason)},
          {"landing_message", r.landing.message},
          {"landing_uavs", r.landing.uavs},
          {"latency_p50_ms", r.latency_p50_ms},
          {"latency_p99_ms", r.latency_p99_ms},
          {"send_errors", r.send_errors},
          {"uavs", uavs}};
}

}  // namespace skein::ground

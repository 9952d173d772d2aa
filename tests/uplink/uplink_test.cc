// The uplink end to end against simulated Crazyflies on sim://, with the swarm's states fed in
// real time from the reference simulator (what the agents publish): streaming, upload, and the
// safety stops (data lost beyond t_m, a UAV that stops answering).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "common/tools/cfsim/sim_link_server.h"
#include "ground_station/uplink.h"
#include "skein/cli/clock.h"
#include "skein/config/load.h"
#include "skein/core/simulator.h"
#include "tests/uplink/circle_scenario.h"

namespace skein::ground {
namespace {

// 6 s of mission; t_m = 0.4 s.
const std::string kScenario = testing_support::CircleScenario(0.4, 30);

class UplinkTest : public testing::Test {
 protected:
  void SetUp() override {
    spec_ = config::ParseSwarmSpec(kScenario, "s.yaml");
    const std::string prefix =
        std::string("uplink_") + testing::UnitTest::GetInstance()->current_test_info()->name();
    for (int i = 1; i <= 4; ++i) {
      config::CrazyflieRobot r;
      r.name = "cf" + std::to_string(i);
      r.uri = "sim://" + prefix + std::to_string(i);
      r.agent_id = i;
      fleet_.robots.push_back(r);
    }
    fleet_.uplink.scale = 0.3;
    fleet_.uplink.min_separation_m = 0.15;  // the transient from the corners passes ~0.2 m
    // On the floor below where each agent starts, as an operator places them.
    const auto x0 = core::MakeInitialStates(spec_);
    for (std::size_t r = 0; r < fleet_.robots.size(); ++r) {
      const core::Vec3 p = ToRoom(fleet_.uplink, x0[r].pos);
      fleet_.robots[r].initial_position_m = {p[0], p[1], 0.0};
    }
    for (std::size_t r = 0; r < fleet_.robots.size(); ++r) {
      cfsim::CrazyflieConfig c;
      c.initial_p_W = fleet_.robots[r].initial_position_m;
      servers_.push_back(std::make_unique<cfsim::SimLinkServer>(prefix + std::to_string(r + 1), c));
      servers_.back()->Start();
    }
    fleet_.uplink.takeoff_duration_s = 1.5;  // 0.5 m at a peak of 0.73 m/s
    fleet_.uplink.land_duration_s = 0.5;
    fleet_.uplink.rate_hz = 50;
    hooks_ = {[this] { return stop_.load(); }, [this] { return finished_.load(); },
              [] { return cli::NowRealtimeNs(); }};
  }
  void TearDown() override {
    if (feeder_.joinable()) feeder_.join();
  }

  // Publishes xi(k) one period ahead of its instant, as the realtime agents do, up to
  // `last_step`; sets finished_ after the last step's instant if it is the mission's end.
  void Feed(SetpointSource* source, std::int64_t start_ns, std::int64_t last_step,
            int silent_agent = 0) {
    feeder_ = std::thread([this, source, start_ns, last_step, silent_agent] {
      core::Simulator sim(spec_);
      for (std::int64_t k = 0; k <= last_step; ++k) {
        const std::int64_t at = start_ns + (k - 1) * cli::SecondsToNs(spec_.sigma_s);
        cli::SleepUntilMonotonic(cli::NowMonotonicNs() + (at - cli::NowRealtimeNs()));
        for (int i = 1; i <= spec_.num_agents; ++i) {
          if (i != silent_agent) source->Update(i, k, sim.states()[i - 1], cli::NowRealtimeNs());
        }
        if (k < last_step) sim.Step();
      }
      if (last_step == spec_.steps) {
        cli::SleepUntilMonotonic(cli::NowMonotonicNs() + cli::SecondsToNs(spec_.sigma_s));
        finished_ = true;
      }
    });
  }

  // Connects, takes off and positions the fleet, then feeds the swarm's states from `lead_s` on
  // up to `last_step`.
  // Owned by the fixture, so that it outlives the feeder thread (joined in TearDown).
  const SetpointSource* TakeOffAndFeed(Uplink* uplink, double lead_s, std::int64_t last_step,
                                       int silent_agent = 0) {
    uplink->Connect();
    EXPECT_FALSE(uplink->TakeOffAndPosition(hooks_).land());
    const std::int64_t start_ns = cli::NowRealtimeNs() + cli::SecondsToNs(lead_s);
    source_ =
        std::make_unique<SetpointSource>(spec_.num_agents, spec_.sigma_s, start_ns, fleet_.uplink);
    Feed(source_.get(), start_ns, last_step, silent_agent);
    return source_.get();
  }

  core::SwarmSpec spec_;
  config::Fleet fleet_;
  std::vector<std::unique_ptr<cfsim::SimLinkServer>> servers_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> finished_{false};
  UplinkHooks hooks_;
  std::unique_ptr<SetpointSource> source_;
  std::thread feeder_;
};

TEST_F(UplinkTest, StreamsTheSwarmAndLandsAtTheEnd) {
  UplinkPlan plan = PlanUplink(spec_, fleet_);
  const auto violation = CheckUplinkPlan(plan, fleet_.uplink);
  ASSERT_FALSE(violation.has_value()) << violation->message;
  const auto mission_end = plan.paths[0].samples.back().pos_m;
  Uplink uplink(fleet_, std::move(plan));
  const auto source = TakeOffAndFeed(&uplink, 0.3, spec_.steps);
  const SafetyDecision d = uplink.Stream(*source, spec_.delays.t_m_s, hooks_);
  EXPECT_EQ(d.reason, LandReason::kMissionEnd) << d.message;
  uplink.LandAll(d, hooks_);
  const UplinkReport report = uplink.Report();
  ASSERT_EQ(report.uavs.size(), 4u);
  for (const UavReport& u : report.uavs) {
    EXPECT_FALSE(u.lost);
    EXPECT_GT(u.setpoints, 250u);  // 50 Hz for >= 6 s
    EXPECT_GT(u.poses, 50u);
    // Within the supervisor's bound all along (else it would have landed early), and close on
    // average: the drone follows a 0.3-scaled swarm moving at a few cm/s.
    EXPECT_LT(u.tracking_max_m, fleet_.uplink.tracking_bound_m) << u.name;
    EXPECT_LT(u.tracking_rms_m, 0.05) << u.name;
    ASSERT_TRUE(u.final_pose.has_value());
    EXPECT_LT(u.final_pose->p_m[2], 0.05) << u.name << " did not land";
  }
  // Landing is vertical, so the first UAV came down below where its agent ended.
  EXPECT_NEAR(report.uavs[0].final_pose->p_m[0], mission_end[0], 0.05);
  EXPECT_GT(report.latency_p50_ms, 0.0);
}

TEST_F(UplinkTest, DataOlderThanTmLandsTheFleet) {
  Uplink uplink(fleet_, PlanUplink(spec_, fleet_));
  const auto source = TakeOffAndFeed(&uplink, 0.2, 8);  // the agents fall silent after step 8
  const auto began = std::chrono::steady_clock::now();
  const SafetyDecision d = uplink.Stream(*source, spec_.delays.t_m_s, hooks_);
  EXPECT_EQ(d.reason, LandReason::kDataLost) << d.message;
  EXPECT_EQ(d.uavs, (std::vector<int>{1, 2, 3, 4}));
  // Step 8's instant is 0.2 s + 8 sigma after the start; t_m later the data is lost.
  const double lost_at_s = 0.2 + 8 * spec_.sigma_s + spec_.delays.t_m_s;
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  EXPECT_GT(waited, lost_at_s - 0.05);
  EXPECT_LT(waited, lost_at_s + 0.2);
  uplink.LandAll(d, hooks_);
  for (const UavReport& u : uplink.Report().uavs) {
    ASSERT_TRUE(u.final_pose.has_value());
    EXPECT_LT(u.final_pose->p_m[2], 0.05) << u.name << " did not land";
  }
}

TEST_F(UplinkTest, AnAgentThatNeverReportsLandsTheFleetOnceTmHasPassed) {
  Uplink uplink(fleet_, PlanUplink(spec_, fleet_));
  const auto source = TakeOffAndFeed(&uplink, 0.2, spec_.steps, /*silent_agent=*/2);
  const auto began = std::chrono::steady_clock::now();
  const SafetyDecision d = uplink.Stream(*source, spec_.delays.t_m_s, hooks_);
  EXPECT_EQ(d.reason, LandReason::kDataLost) << d.message;
  EXPECT_EQ(d.uavs, std::vector<int>{2});
  const double waited =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
  EXPECT_GT(waited, 0.2 + spec_.delays.t_m_s - 0.05);  // the start, then t_m
  EXPECT_LT(waited, 0.2 + spec_.delays.t_m_s + 0.2);
  uplink.LandAll(d, hooks_);
}

TEST_F(UplinkTest, AUavThatStopsAnsweringIsReportedAndTheOthersLand) {
  Uplink uplink(fleet_, PlanUplink(spec_, fleet_));
  const auto source = TakeOffAndFeed(&uplink, 0.2, spec_.steps);
  std::thread killer([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    servers_[2]->Stop();  // UAV 3 goes silent mid-flight
  });
  const SafetyDecision d = uplink.Stream(*source, spec_.delays.t_m_s, hooks_);
  killer.join();
  EXPECT_EQ(d.reason, LandReason::kUavLost) << d.message;
  EXPECT_EQ(d.uavs, std::vector<int>{3});
  uplink.LandAll(d, hooks_);
  const UplinkReport report = uplink.Report();
  EXPECT_TRUE(report.uavs[2].lost);
  for (int r : {0, 1, 3}) {
    EXPECT_FALSE(report.uavs[r].lost);
    EXPECT_LT(report.uavs[r].final_pose->p_m[2], 0.05) << report.uavs[r].name << " did not land";
  }
  stop_ = true;
}

TEST_F(UplinkTest, AStopRequestLandsTheFleet) {
  Uplink uplink(fleet_, PlanUplink(spec_, fleet_));
  const auto source = TakeOffAndFeed(&uplink, 0.2, spec_.steps);
  std::thread interrupt([this] {
    std::this_thread::sleep_for(std::chrono::milliseconds(800));
    stop_ = true;  // what SIGINT does through cli::StopRequested()
  });
  const SafetyDecision d = uplink.Stream(*source, spec_.delays.t_m_s, hooks_);
  interrupt.join();
  EXPECT_EQ(d.reason, LandReason::kInterrupted);
  uplink.LandAll(d, hooks_);  // a second stop request must not abort the landing
  for (const UavReport& u : uplink.Report().uavs) {
    EXPECT_FALSE(u.lost);
    EXPECT_LT(u.final_pose->p_m[2], 0.05) << u.name << " did not land";
  }
}

TEST_F(UplinkTest, UploadsFittedTrajectoriesReadsThemBackAndFliesThem) {
  UplinkPlan plan = PlanUplink(spec_, fleet_);
  Uplink uplink(fleet_, plan);
  uplink.Connect();
  constexpr double kFitErrorM = 0.005;
  uplink.Upload(kFitErrorM);  // throws unless every write is acknowledged and reads back equal
  for (std::size_t r = 0; r < servers_.size(); ++r) {
    servers_[r]->Stop();
    const auto memory = servers_[r]->drone().trajectory_memory();
    const auto pieces = crtp::DeserializePoly4d(
        memory.subspan(0, uplink.Report().uavs[r].pieces * crtp::kPoly4dPieceBytes));
    // The drone's memory holds pieces that evaluate to the planned path within the fit error.
    const auto& path = plan.paths[r];
    const double t0 = plan.timeline.mission_start_s();
    for (const auto& sample : path.samples) {
      if (sample.time_s < t0) continue;
      const auto e = crtp::EvaluatePiecewise(pieces, static_cast<float>(sample.time_s - t0));
      EXPECT_NEAR(e.p_m[0], sample.pos_m[0], kFitErrorM + 1e-6);
      EXPECT_NEAR(e.p_m[1], sample.pos_m[1], kFitErrorM + 1e-6);
    }
    servers_[r]->Start();
  }
  ASSERT_FALSE(uplink.TakeOffAndPosition(hooks_).land());
  const SafetyDecision d = uplink.FlyUploaded(hooks_);
  EXPECT_EQ(d.reason, LandReason::kMissionEnd) << d.message;
  uplink.LandAll(d, hooks_);
  for (const UavReport& u : uplink.Report().uavs) {
    EXPECT_GE(u.pieces, 1u);
    EXPECT_LE(u.fit_error_m, kFitErrorM);
    EXPECT_GT(u.poses, 50u);
    // The drone flies the fitted pieces; its distance from the planned path is the fit error
    // plus the tracking lag of the simulated position loop.
    EXPECT_LT(u.tracking_max_m, kFitErrorM + fleet_.uplink.tracking_bound_m) << u.name;
    EXPECT_LT(u.tracking_rms_m, kFitErrorM + 0.05) << u.name;
  }
}

}  // namespace
}  // namespace skein::ground

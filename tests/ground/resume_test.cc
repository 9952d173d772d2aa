// A ground station restarted with --resume: which recordings it may go on with (the same scenario
// and mode, a published, unfinished mission, in realtime one not over yet), what it reads back (the
// mission to publish again, where the recording stopped), and that a rejoin state's missing input
// leaves the previous row's input alone.
#include "ground_station/resume.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace skein::ground {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kStart = 1'700'000'000'000'000'000;

class ResumeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() /
             ("skein_resume_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
              "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db"))
                .string();
    fs::remove(path_);
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path_ + suffix);
  }
  // What skein-ground writes into a new recording, up to the mission and `states` steps.
  void Recording(bool with_mission, std::int64_t states) {
    Recorder rec(path_, Recorder::OpenMode::kCreate);
    rec.SetMeta(meta_key::kScenarioYaml, "name: x\n");
    rec.SetMeta(meta_key::kMode, "realtime");
    rec.SetMeta(meta_key::kSteps, "400");
    rec.RecordEvent(1, "start", "skein-ground realtime");
    if (with_mission) {
      rec.SetMeta(meta_key::kMissionRevision, "1234");
      rec.SetMeta(meta_key::kMissionStartTimeNs, std::to_string(kStart));
    }
    for (std::int64_t k = 0; k < states; ++k) {
      StateSample s;
      s.agent_id = 1;
      s.step = k;
      s.received_ns = kStart + k * 50'000'000;
      rec.RecordState(s, 0.05);
    }
  }
  ResumeRequest Request(std::int64_t now) const {
    return {"name: x\n", cli::RunMode::kRealtime, 0.05, 2, now};
  }
  std::string path_;
};

TEST_F(ResumeTest, ReadsTheMissionBackAndWhereTheRecordingStopped) {
  Recording(true, 120);
  Recorder rec(path_, Recorder::OpenMode::kOpen);
  const ResumePoint p = CheckResumable(rec, Request(kStart + 7'000'000'000));
  EXPECT_EQ(p.revision, 1234u);
  EXPECT_EQ(p.start_time_ns, kStart);
  EXPECT_EQ(p.steps, 400);
  EXPECT_EQ(p.last_step, 119);
  EXPECT_EQ(p.last_received_ns, kStart + std::int64_t{119} * 50'000'000);
  EXPECT_EQ(p.runs, 1);
  const std::string gap = DescribeGap(p, kStart + 7'950'000'000);
  EXPECT_NE(gap.find("step 119"), std::string::npos) << gap;
  EXPECT_NE(gap.find("(2.0 s)"), std::string::npos) << gap;
}

TEST_F(ResumeTest, RefusesAnotherScenarioModeAFinishedOrAnOverMission) {
  Recording(true, 10);
  Recorder rec(path_, Recorder::OpenMode::kOpen);
  ResumeRequest other = Request(kStart);
  other.scenario_yaml = "name: y\n";
  EXPECT_THROW(CheckResumable(rec, other), ResumeRefused);
  ResumeRequest lockstep = Request(kStart);
  lockstep.mode = cli::RunMode::kLockstep;
  EXPECT_THROW(CheckResumable(rec, lockstep), ResumeRefused);
  // 400 steps of 0.05 s (+ tau_m + 2): over 20.2 s after the start.
  EXPECT_NO_THROW(CheckResumable(rec, Request(kStart + 20'000'000'000)));
  EXPECT_THROW(CheckResumable(rec, Request(kStart + 21'000'000'000)), ResumeRefused);
  rec.RecordEvent(2, "finished", "step 400/400");
  rec.Commit();
  try {
    CheckResumable(rec, Request(kStart));
    FAIL() << "a finished mission was resumed";
  } catch (const ResumeRefused& e) {
    EXPECT_NE(std::string(e.what()).find("finished"), std::string::npos) << e.what();
  }
}

TEST_F(ResumeTest, RefusesARecordingWithoutAMission) {
  Recording(false, 0);
  Recorder rec(path_, Recorder::OpenMode::kOpen);
  EXPECT_THROW(CheckResumable(rec, Request(kStart)), ResumeRefused);
}

TEST_F(ResumeTest, ARejoinStateKeepsThePreviousRowsInput) {
  Recorder rec(path_, Recorder::OpenMode::kCreate);
  StateSample s;
  s.agent_id = 2;
  s.step = 11;
  s.input = {1, 2, 3};
  s.internal_delay = 1;
  rec.RecordState(s, 0.05);  // u(10) with xi(11)
  s.step = 10;
  s.has_input = false;  // a rejoin at step 10: no control step produced it
  s.input = {0, 0, 0};
  rec.RecordState(s, 0.05);
  StateSample rejoin = s;
  rejoin.step = 11;
  rec.RecordState(rejoin, 0.05);  // must not clear u(10)
  rec.Commit();
  int rows = 0;
  rec.ForEachState([&](const StoredState& row) {
    if (row.step != 10) return;
    ++rows;
    ASSERT_TRUE(row.input);
    EXPECT_EQ((*row.input)[2], 3.0);
    EXPECT_EQ(row.internal_delay, 1);
  });
  EXPECT_EQ(rows, 1);
}

}  // namespace
}  // namespace skein::ground

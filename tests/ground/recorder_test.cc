#include "ground_station/recorder.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ground_station/export.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/core/simulator.h"

namespace skein::ground {
namespace {

namespace fs = std::filesystem;

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// The shipped scenario with its step count replaced, as text (what skein_ground stores in meta).
std::string ScenarioText(const std::string& file, std::int64_t steps) {
  const std::string text = ReadFile(fs::path(SKEIN_CONFIG_DIR) / file);
  return std::regex_replace(text, std::regex(R"(\nsteps:\s*\d+)"),
                            "\nsteps: " + std::to_string(steps));
}

StateSample MakeSample(int agent_id, std::int64_t step, double base) {
  StateSample s;
  s.agent_id = agent_id;
  s.step = step;
  s.state.pos = {base + 0.1, base + 0.2, -0.0};
  s.state.vel = {base + 0.4, -0.0, base + 0.6};
  s.input = {base - 1.0, base - 2.0, base - 3.0};
  s.internal_delay = static_cast<int>(step % 3);
  s.source_time_ns = 1000 * step + agent_id;
  s.received_ns = 2000 * step + agent_id;
  return s;
}

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("skein_recorder_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    db_ = (dir_ / "run.db").string();
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::vector<StoredState> ReadStates() const {
    const Recorder rec(db_, Recorder::OpenMode::kOpen);
    std::vector<StoredState> out;
    rec.ForEachState([&](const StoredState& s) { out.push_back(s); });
    return out;
  }

  fs::path dir_;
  std::string db_;
};

TEST_F(RecorderTest, StoresStateAndNextInputInOneRowAcrossReopen) {
  // Given a recording of steps 0..2 of two agents, committed, with a link and an event.
  {
    Recorder rec(db_, Recorder::OpenMode::kCreate);
    rec.SetMeta(meta_key::kScenarioName, "unit");
    for (std::int64_t step = 0; step <= 2; ++step) {
      for (int id = 1; id <= 2; ++id)
        rec.RecordState(MakeSample(id, step, 10.0 * static_cast<double>(step) + id), 0.2);
      rec.Commit();
    }
    rec.RecordLink(0, 1, 2, true, 1, 2);
    rec.RecordLink(1, 1, 2, false, -1, -1);
    rec.RecordEvent(5, "start", "unit test");
  }  // the destructor commits the last batch

  // When it is reopened, then row (s, i) holds xi(s) and the input u(s) of the state of step s+1.
  const std::vector<StoredState> rows = ReadStates();
  ASSERT_EQ(rows.size(), 6u);
  for (const StoredState& r : rows) {
    const StateSample own =
        MakeSample(r.agent_id, r.step, 10.0 * static_cast<double>(r.step) + r.agent_id);
    ASSERT_TRUE(r.state.has_value());
    EXPECT_EQ(r.state->pos, own.state.pos);
    EXPECT_EQ(r.state->vel, own.state.vel);
    EXPECT_TRUE(std::signbit(r.state->pos[2])) << "-0.0 must survive the round trip";
    EXPECT_EQ(r.source_time_ns, own.source_time_ns);
    EXPECT_EQ(r.received_ns, own.received_ns);
    if (r.step == 2) {
      EXPECT_FALSE(r.input.has_value()) << "the last step's input never arrived";
      EXPECT_FALSE(r.internal_delay.has_value());
    } else {
      const StateSample next =
          MakeSample(r.agent_id, r.step + 1, 10.0 * static_cast<double>(r.step + 1) + r.agent_id);
      ASSERT_TRUE(r.input.has_value());
      EXPECT_EQ(*r.input, next.input);
      EXPECT_EQ(r.internal_delay, next.internal_delay);
    }
  }
  const Recorder rec(db_, Recorder::OpenMode::kOpen);
  EXPECT_EQ(rec.ReadMeta().at(meta_key::kScenarioName), "unit");
  std::vector<StoredLink> links;
  rec.ForEachLink([&](const StoredLink& l) { links.push_back(l); });
  ASSERT_EQ(links.size(), 2u);
  EXPECT_TRUE(links[0].alive);
  EXPECT_EQ(links[0].delay_ij, 1);
  EXPECT_EQ(links[0].delay_ji, 2);
  EXPECT_FALSE(links[1].alive);
  EXPECT_EQ(links[1].delay_ij, -1);
  EXPECT_EQ(rec.CheckIntegrity(), "ok");
}

TEST_F(RecorderTest, InputArrivingBeforeItsStateKeepsBothHalves) {
  {
    Recorder rec(db_, Recorder::OpenMode::kCreate);
    rec.RecordState(MakeSample(1, 1, 1.0), 0.2);  // fills the input of row 0 first
    rec.RecordState(MakeSample(1, 0, 0.0), 0.2);
  }
  const std::vector<StoredState> rows = ReadStates();
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_TRUE(rows[0].state.has_value());
  ASSERT_TRUE(rows[0].input.has_value());
  EXPECT_EQ(*rows[0].input, MakeSample(1, 1, 1.0).input);
  EXPECT_EQ(rows[0].state->pos, MakeSample(1, 0, 0.0).state.pos);
}

TEST_F(RecorderTest, RefusesToOverwriteAndToOpenMissing) {
  { Recorder rec(db_, Recorder::OpenMode::kCreate); }
  EXPECT_THROW(
      {
        try {
          Recorder again(db_, Recorder::OpenMode::kCreate);
        } catch (const RecorderError& e) {
          EXPECT_TRUE(std::regex_search(e.what(), std::regex("run\\.db' already exists")))
              << e.what();
          throw;
        }
      },
      RecorderError);
  EXPECT_THROW(Recorder((dir_ / "missing.db").string(), Recorder::OpenMode::kOpen), RecorderError);
}

TEST_F(RecorderTest, KillLosesOnlyTheUncommittedBatch) {
  // Given a child process that commits step 0, writes step 1 without committing, and is killed.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    try {
      Recorder rec(db_, Recorder::OpenMode::kCreate);
      for (int id = 1; id <= 3; ++id) rec.RecordState(MakeSample(id, 0, id), 0.2);
      rec.RecordLink(0, 1, 2, true, 0, 1);
      rec.Commit();
      for (int id = 1; id <= 3; ++id) rec.RecordState(MakeSample(id, 1, id), 0.2);
      rec.RecordLink(1, 1, 2, true, 2, 2);
      if (!rec.batch_open()) ::_exit(3);
      ::raise(SIGKILL);  // no destructor, no commit, no atexit
    } catch (...) {
      ::_exit(2);
    }
    ::_exit(4);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status)) << "child exited with " << WEXITSTATUS(status);
  EXPECT_EQ(WTERMSIG(status), SIGKILL);

  // Then the committed batch is there, the open one is not, and the database is sound.
  const Recorder rec(db_, Recorder::OpenMode::kOpen);
  EXPECT_EQ(rec.CheckIntegrity(), "ok");
  std::vector<StoredState> rows;
  rec.ForEachState([&](const StoredState& s) { rows.push_back(s); });
  ASSERT_EQ(rows.size(), 3u);
  for (const StoredState& r : rows) {
    EXPECT_EQ(r.step, 0);
    EXPECT_FALSE(r.input.has_value()) << "the input half came with the uncommitted step 1";
  }
  std::vector<StoredLink> links;
  rec.ForEachLink([&](const StoredLink& l) { links.push_back(l); });
  ASSERT_EQ(links.size(), 1u);
  EXPECT_EQ(links[0].step, 0);
}

// Records a simulator run the way the wire delivers it (the state of step s carries u(s-1); link
// ends normalised to i < j) and checks that the export equals skein-sim's CSVs byte for byte.
TEST_F(RecorderTest, ExportOfALockstepRecordingEqualsSkeinSimCsv) {
  constexpr std::int64_t kSteps = 120;
  const std::string yaml = ScenarioText("paper_switching_tau2.yaml", kSteps);
  const core::SwarmSpec spec = config::ParseSwarmSpec(yaml, "paper_switching_tau2.yaml");
  ASSERT_EQ(spec.steps, kSteps);
  fs::create_directories(dir_ / "sim");
  {
    cli::StatesCsvWriter sim_states((dir_ / "sim" / "states.csv").string(), spec.sigma_s);
    cli::LinksCsvWriter sim_links((dir_ / "sim" / "links.csv").string());
    Recorder rec(db_, Recorder::OpenMode::kCreate);
    rec.SetMeta(meta_key::kScenarioYaml, yaml);
    rec.SetMeta(meta_key::kConfigPath, "paper_switching_tau2.yaml");
    core::Simulator sim(spec);
    std::vector<core::Vec3> last_input(spec.num_agents);
    std::vector<int> last_delay(spec.num_agents, -1);
    auto record_states = [&](std::int64_t step, const std::vector<core::AgentState>& xi) {
      for (int i = 0; i < spec.num_agents; ++i) {
        StateSample s;
        s.agent_id = i + 1;
        s.step = step;
        s.state = xi[i];
        s.input = last_input[i];
        s.internal_delay = last_delay[i];
        rec.RecordState(s, spec.sigma_s);
      }
    };
    for (std::int64_t t = 0; t < kSteps; ++t) {
      record_states(t, sim.states());
      const core::StepView& v = sim.Step();
      sim_states.Write(v);
      sim_links.Write(v);
      for (int e = 0; e < v.topology->num_edges(); ++e) {
        const core::Edge& ed = v.topology->edges()[e];
        const int lo = std::min(ed.i, ed.j), hi = std::max(ed.i, ed.j);
        const bool alive = v.network->link_alive[e] != 0;
        rec.RecordLink(t, lo + 1, hi + 1, alive,
                       v.network->channel_delay[core::Topology::ChannelId(e, lo, hi)],
                       v.network->channel_delay[core::Topology::ChannelId(e, hi, lo)]);
      }
      for (int i = 0; i < spec.num_agents; ++i) {
        last_input[i] = v.inputs[i];
        last_delay[i] = v.network->internal_delay[i];
      }
      rec.Commit();
    }
    record_states(kSteps, sim.states());  // the final state carries u(kSteps - 1)
  }
  // Sanity: the scenario has a link whose file orientation is i > j ([4, 1]).
  ASSERT_TRUE(std::any_of(spec.edges.begin(), spec.edges.end(),
                          [](const core::Edge& e) { return e.i > e.j; }));

  const ExportResult r = ExportRecording(db_, (dir_ / "export").string());
  EXPECT_EQ(r.state_rows, kSteps * spec.num_agents);
  EXPECT_EQ(r.link_rows, kSteps * static_cast<std::int64_t>(spec.edges.size()));
  const std::string sim_states = ReadFile(dir_ / "sim" / "states.csv");
  ASSERT_GT(sim_states.size(), 1000u);
  EXPECT_TRUE(sim_states == ReadFile(r.states_path)) << "states.csv differs from skein-sim's";
  EXPECT_TRUE(ReadFile(dir_ / "sim" / "links.csv") == ReadFile(r.links_path))
      << "links.csv differs from skein-sim's";
}

TEST_F(RecorderTest, ExportWritesEmptyInputWhenTheNextStateIsMissing) {
  const std::string yaml = ScenarioText("paper_fixed.yaml", 3);
  {
    Recorder rec(db_, Recorder::OpenMode::kCreate);
    rec.SetMeta(meta_key::kScenarioYaml, yaml);
    rec.RecordState(MakeSample(2, 0, 0.0), 0.2);
  }
  const ExportResult r = ExportRecording(db_, (dir_ / "out").string());
  std::istringstream lines(ReadFile(r.states_path));
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  EXPECT_EQ(r.state_rows, 1);
  EXPECT_TRUE(std::regex_match(row, std::regex(R"(0,0,2,0\.10000000000000001,.*,,,,)"))) << row;
}

TEST_F(RecorderTest, ExportNeedsTheScenario) {
  { Recorder rec(db_, Recorder::OpenMode::kCreate); }
  EXPECT_THROW(ExportRecording(db_, (dir_ / "out").string()), std::runtime_error);
}

}  // namespace
}  // namespace skein::ground

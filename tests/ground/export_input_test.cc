// `skein-ground export` opens its input read-only and refuses, with a clear message, any file that
// is not a skein recording; the refused file is left byte-for-byte unchanged (an export pointed at
// an empty file once turned it into a database).

#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "ground_station/export.h"
#include "ground_station/recorder.h"

namespace skein::ground {
namespace {

namespace fs = std::filesystem;

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

class ExportInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("skein_export_input_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // Exports `input`, which must be refused with a message matching `why`; the file (if any) must
  // be unchanged, no SQLite side file may appear, and no CSV may be written.
  void ExpectRefused(const fs::path& input, const std::string& why) {
    const bool existed = fs::exists(input);
    const std::string before = existed ? Slurp(input) : "";
    try {
      ExportRecording(input.string(), (dir_ / "out").string());
      ADD_FAILURE() << "exported " << input;
    } catch (const RecorderError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(why))) << e.what();
      EXPECT_NE(std::string(e.what()).find(input.string()), std::string::npos) << e.what();
    }
    EXPECT_EQ(fs::exists(input), existed);
    if (existed) {
      EXPECT_EQ(Slurp(input), before) << "the input was modified";
    }
    EXPECT_FALSE(fs::exists(input.string() + "-wal"));
    EXPECT_FALSE(fs::exists(input.string() + "-journal"));
    EXPECT_FALSE(fs::exists(dir_ / "out" / "states.csv"));
  }

  fs::path dir_;
};

TEST_F(ExportInputTest, RefusesAMissingFileWithoutCreatingIt) {
  ExpectRefused(dir_ / "missing.db", "does not exist");
}

TEST_F(ExportInputTest, RefusesAnEmptyFileAndLeavesItEmpty) {
  const fs::path empty = dir_ / "empty.db";
  std::ofstream(empty).close();
  ExpectRefused(empty, "is empty, so it is not a skein recording");
  EXPECT_EQ(fs::file_size(empty), 0u);
}

TEST_F(ExportInputTest, RefusesATextFile) {
  const fs::path text = dir_ / "notes.txt";
  std::ofstream(text) << "name: not a database\nsteps: 3\n";
  ExpectRefused(text, "is not an SQLite database");
}

TEST_F(ExportInputTest, RefusesAFileWithTheSqliteHeaderButGarbage) {
  const fs::path bad = dir_ / "garbage.db";
  std::ofstream(bad, std::ios::binary)
      << std::string("SQLite format 3\0", 16) << std::string(4096, '\x5a');
  ExpectRefused(bad, "not a skein recording");
}

TEST_F(ExportInputTest, RefusesAnotherProgramsSqliteDatabase) {
  const fs::path other = dir_ / "other.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(other.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
                         "CREATE TABLE photos(id INTEGER, data BLOB);",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  ExpectRefused(other, "without skein's '(links|states)' table");
}

TEST_F(ExportInputTest, RefusesARecordingWhoseStatesTableLacksColumns) {
  const fs::path old = dir_ / "old.db";
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(old.c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db,
                         "CREATE TABLE meta(key TEXT PRIMARY KEY, value TEXT);"
                         "CREATE TABLE states(step INTEGER, agent INTEGER, x, y, z);"
                         "CREATE TABLE links(step, i, j, alive, delay_ij, delay_ji);",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  ExpectRefused(old, "'states' table has no column 'vx'");
}

// A real recording still exports, and the export does not modify it either.
TEST_F(ExportInputTest, AValidRecordingIsReadWithoutBeingModified) {
  const fs::path db = dir_ / "run.db";
  {
    Recorder rec(db.string(), Recorder::OpenMode::kCreate);
    rec.SetMeta(meta_key::kScenarioYaml, "num_agents: 2\nsigma: 0.2\nedges: [[1, 2]]\nsteps: 3\n");
    StateSample s;
    s.agent_id = 1;
    s.step = 0;
    rec.RecordState(s, 0.2);
    rec.RecordLink(0, 1, 2, true, 0, 0);
  }
  const std::string before = Slurp(db);
  const ExportResult r = ExportRecording(db.string(), (dir_ / "out").string());
  EXPECT_EQ(r.state_rows, 1);
  EXPECT_EQ(r.link_rows, 1);
  EXPECT_EQ(Slurp(db), before);
}

}  // namespace
}  // namespace skein::ground

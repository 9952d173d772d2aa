#include "ground_station/export.h"

#include <sqlite3.h>

#include <array>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ground_station/recorder.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/core/reference.h"

namespace skein::ground {
namespace {

/// The tables and columns an export reads; a database without them is not a skein recording.
const std::map<std::string, std::vector<std::string>>& RequiredSchema() {
  static const std::map<std::string, std::vector<std::string>> schema = {
      {"meta", {"key", "value"}},
      {"states",
       {"step", "agent", "x", "y", "z", "vx", "vy", "vz", "ux", "uy", "uz", "internal_delay",
        "source_time_ns", "received_ns"}},
      {"links", {"step", "i", "j", "alive", "delay_ij", "delay_ji"}},
  };
  return schema;
}

/// A recording opened read-only (SQLITE_OPEN_READONLY): an export never writes to its input, so
/// pointing it at the wrong file cannot turn that file into a database (Recorder's kOpen mode is
/// read-write and creates the schema). The checks before sqlite3_open_v2 give a clear message for
/// a missing, empty or non-SQLite file; the schema check for another program's database.
class RecordingReader {
 public:
  explicit RecordingReader(const std::string& path) : path_(path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (ec || !std::filesystem::exists(status)) Refuse("does not exist");
    if (!std::filesystem::is_regular_file(status)) Refuse("is not a regular file");
    if (std::filesystem::file_size(path, ec) == 0 && !ec) Refuse("is empty");
    {
      // The 16-byte header of every SQLite 3 database file.
      static constexpr char kMagic[] = "SQLite format 3";
      std::array<char, sizeof(kMagic)> head{};
      std::ifstream in(path, std::ios::binary);
      if (!in) Refuse("cannot be read");
      in.read(head.data(), static_cast<std::streamsize>(head.size()));
      if (in.gcount() != static_cast<std::streamsize>(head.size()) ||
          std::memcmp(head.data(), kMagic, sizeof(kMagic)) != 0) {
        Refuse("is not an SQLite database");
      }
    }
    sqlite3* raw = nullptr;
    const int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
    db_.reset(raw);  // a handle is returned even on failure and must be closed
    if (rc != SQLITE_OK) Fail("cannot open read-only");
    sqlite3_busy_timeout(db_.get(), 5000);  // a ground station may still be writing it
    for (const auto& [table, columns] : RequiredSchema()) {
      std::set<std::string> have;
      internal::Statement q = Prepare("SELECT name FROM pragma_table_info(?1)");
      sqlite3_bind_text(q.get(), 1, table.c_str(), -1, SQLITE_TRANSIENT);
      int step_rc;
      while ((step_rc = sqlite3_step(q.get())) == SQLITE_ROW) have.insert(Text(q.get(), 0));
      if (step_rc != SQLITE_DONE) Fail("reading the schema");
      if (have.empty()) Refuse("is an SQLite database without skein's '" + table + "' table");
      for (const std::string& c : columns) {
        if (have.count(c) == 0) {
          Refuse("is an SQLite database whose '" + table + "' table has no column '" + c + "'");
        }
      }
    }
  }

  std::map<std::string, std::string> ReadMeta() const {
    internal::Statement q = Prepare("SELECT key, value FROM meta");
    std::map<std::string, std::string> out;
    int rc;
    while ((rc = sqlite3_step(q.get())) == SQLITE_ROW) out[Text(q.get(), 0)] = Text(q.get(), 1);
    if (rc != SQLITE_DONE) Fail("reading meta");
    return out;
  }

  template <class Fn>
  void ForEachState(Fn&& fn) const {
    internal::Statement q = Prepare(
        "SELECT step, agent, x, y, z, vx, vy, vz, ux, uy, uz, internal_delay, source_time_ns, "
        "received_ns FROM states ORDER BY step, agent");
    sqlite3_stmt* s = q.get();
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      StoredState row;
      row.step = sqlite3_column_int64(s, 0);
      row.agent_id = sqlite3_column_int(s, 1);
      if (!IsNull(s, 2)) {
        core::AgentState xi;
        for (int a = 0; a < 3; ++a) xi.pos[a] = sqlite3_column_double(s, 2 + a);
        for (int a = 0; a < 3; ++a) xi.vel[a] = sqlite3_column_double(s, 5 + a);
        row.state = xi;
      }
      if (!IsNull(s, 8)) {
        core::Vec3 u;
        for (int a = 0; a < 3; ++a) u[a] = sqlite3_column_double(s, 8 + a);
        row.input = u;
      }
      if (!IsNull(s, 11)) row.internal_delay = sqlite3_column_int(s, 11);
      row.source_time_ns = sqlite3_column_int64(s, 12);
      row.received_ns = sqlite3_column_int64(s, 13);
      fn(row);
    }
    if (rc != SQLITE_DONE) Fail("reading states");
  }

  template <class Fn>
  void ForEachLink(Fn&& fn) const {
    internal::Statement q =
        Prepare("SELECT step, i, j, alive, delay_ij, delay_ji FROM links ORDER BY step, i, j");
    sqlite3_stmt* s = q.get();
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      StoredLink row;
      row.step = sqlite3_column_int64(s, 0);
      row.i = sqlite3_column_int(s, 1);
      row.j = sqlite3_column_int(s, 2);
      row.alive = sqlite3_column_int(s, 3) != 0;
      row.delay_ij = IsNull(s, 4) ? -1 : sqlite3_column_int(s, 4);
      row.delay_ji = IsNull(s, 5) ? -1 : sqlite3_column_int(s, 5);
      fn(row);
    }
    if (rc != SQLITE_DONE) Fail("reading links");
  }

 private:
  static bool IsNull(sqlite3_stmt* s, int col) {
    return sqlite3_column_type(s, col) == SQLITE_NULL;
  }
  static std::string Text(sqlite3_stmt* s, int col) {
    const unsigned char* t = sqlite3_column_text(s, col);
    return t == nullptr ? std::string()
                        : std::string(reinterpret_cast<const char*>(t),
                                      static_cast<std::size_t>(sqlite3_column_bytes(s, col)));
  }

  internal::Statement Prepare(const char* sql) const {
    sqlite3_stmt* raw = nullptr;
    if (sqlite3_prepare_v2(db_.get(), sql, -1, &raw, nullptr) != SQLITE_OK) {
      sqlite3_finalize(raw);
      // A file with the SQLite header but garbage pages fails here ("file is not a database").
      Fail("not a readable skein recording");
    }
    return internal::Statement(raw);
  }

  [[noreturn]] void Refuse(const std::string& why) const {
    throw RecorderError("cannot export '" + path_ + "': the file " + why +
                        ", so it is not a skein recording (skein-ground --db writes one); it was "
                        "left unchanged");
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw RecorderError("cannot export '" + path_ + "': " + what + ": " +
                        (db_ ? sqlite3_errmsg(db_.get()) : "out of memory") +
                        " (not a skein recording?); it was left unchanged");
  }

  std::string path_;
  std::unique_ptr<sqlite3, internal::DbCloser> db_;
};

// Writes one step's recorded links in the scenario's edge order, then any others by (i, j).
std::int64_t WriteLinkStep(const std::vector<core::Edge>& edges,
                           std::map<std::pair<int, int>, StoredLink>* rows,
                           cli::LinksCsvWriter* out) {
  std::int64_t written = 0;
  auto write = [&](const StoredLink& l, int i, int j, bool swapped) {
    cli::LinkRow row;
    row.step = l.step;
    row.i = i;
    row.j = j;
    row.alive = l.alive;
    row.delay_ij = swapped ? l.delay_ji : l.delay_ij;
    row.delay_ji = swapped ? l.delay_ij : l.delay_ji;
    out->WriteRow(row);
    ++written;
  };
  for (const core::Edge& e : edges) {
    const int i = e.i + 1, j = e.j + 1;
    if (auto it = rows->find({i, j}); it != rows->end()) {
      write(it->second, i, j, false);
      rows->erase(it);
    } else if (it = rows->find({j, i}); it != rows->end()) {
      write(it->second, i, j, true);
      rows->erase(it);
    }
  }
  for (const auto& [ij, l] : *rows) write(l, ij.first, ij.second, false);
  rows->clear();
  return written;
}

}  // namespace

ExportResult ExportRecording(const std::string& db_path, const std::string& out_dir) {
  const RecordingReader rec(db_path);
  const std::map<std::string, std::string> meta = rec.ReadMeta();
  const auto yaml = meta.find(meta_key::kScenarioYaml);
  if (yaml == meta.end()) {
    throw std::runtime_error("recording '" + db_path + "' has no '" + meta_key::kScenarioYaml +
                             "' in its meta table");
  }
  const auto source = meta.find(meta_key::kConfigPath);
  core::SwarmSpec spec = config::ParseSwarmSpec(
      yaml->second, source != meta.end() ? source->second : db_path + ":meta");
  // The run's step count, which the ground station's --steps may have set.
  if (const auto steps = meta.find(meta_key::kSteps); steps != meta.end()) {
    const std::string& text = steps->second;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), spec.steps);
    if (ec != std::errc() || end != text.data() + text.size() || spec.steps < 1) {
      throw std::runtime_error("recording '" + db_path + "': meta '" + meta_key::kSteps +
                               "' is not a step count: '" + text + "'");
    }
  }
  const core::ReferenceModel reference(spec);

  std::filesystem::create_directories(out_dir);
  ExportResult result;
  result.states_path = (std::filesystem::path(out_dir) / "states.csv").string();
  result.links_path = (std::filesystem::path(out_dir) / "links.csv").string();

  cli::StatesCsvWriter states(result.states_path, spec.sigma_s);
  rec.ForEachState([&](const StoredState& s) {
    if (!s.state || s.step < 0 || s.step >= spec.steps) return;
    if (s.agent_id < 1 || s.agent_id > spec.num_agents) return;
    cli::StateRow row;
    row.step = s.step;
    row.agent_id = s.agent_id;
    row.state = *s.state;
    row.ref = reference.At(s.agent_id - 1, s.step);
    row.input = s.input;
    row.internal_delay = s.internal_delay;
    states.WriteRow(row);
    ++result.state_rows;
  });

  cli::LinksCsvWriter links(result.links_path);
  std::map<std::pair<int, int>, StoredLink> step_rows;
  std::int64_t current = -1;
  rec.ForEachLink([&](const StoredLink& l) {
    if (l.step < 0 || l.step >= spec.steps) return;
    if (l.step != current) {
      result.link_rows += WriteLinkStep(spec.edges, &step_rows, &links);
      current = l.step;
    }
    step_rows[{l.i, l.j}] = l;
  });
  result.link_rows += WriteLinkStep(spec.edges, &step_rows, &links);
  return result;
}

}  // namespace skein::ground

#include "ground_station/recorder.h"

#include <sqlite3.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace skein::ground {
namespace internal {

void DbCloser::operator()(sqlite3* db) const { sqlite3_close_v2(db); }
void StatementFinalizer::operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }

}  // namespace internal

namespace {

// Float columns are untyped on purpose (see recorder.h: REAL affinity loses -0.0).
constexpr const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS states(
  step INTEGER NOT NULL, agent INTEGER NOT NULL, t_s,
  x, y, z, vx, vy, vz, ux, uy, uz, internal_delay INTEGER,
  source_time_ns INTEGER, received_ns INTEGER,
  PRIMARY KEY(step, agent));
CREATE TABLE IF NOT EXISTS links(
  step INTEGER NOT NULL, i INTEGER NOT NULL, j INTEGER NOT NULL, alive INTEGER NOT NULL,
  delay_ij INTEGER, delay_ji INTEGER,
  PRIMARY KEY(step, i, j));
CREATE TABLE IF NOT EXISTS events(t_ns INTEGER NOT NULL, kind TEXT NOT NULL, detail TEXT);
)sql";

// Writes the state half of a row; the input columns of an existing row are kept.
constexpr const char* kPutState = R"sql(
INSERT INTO states(step, agent, t_s, x, y, z, vx, vy, vz, source_time_ns, received_ns)
  VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11)
  ON CONFLICT(step, agent) DO UPDATE SET t_s = excluded.t_s, x = excluded.x, y = excluded.y,
    z = excluded.z, vx = excluded.vx, vy = excluded.vy, vz = excluded.vz,
    source_time_ns = excluded.source_time_ns, received_ns = excluded.received_ns)sql";

// Writes the input half of a row; the state columns of an existing row are kept.
constexpr const char* kPutInput = R"sql(
INSERT INTO states(step, agent, t_s, ux, uy, uz, internal_delay)
  VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7)
  ON CONFLICT(step, agent) DO UPDATE SET ux = excluded.ux, uy = excluded.uy, uz = excluded.uz,
    internal_delay = excluded.internal_delay)sql";

// How long a writer waits for a concurrent reader's lock (e.g. an export during a run) [ms].
constexpr int kBusyTimeoutMs = 5000;

bool IsNull(sqlite3_stmt* s, int col) { return sqlite3_column_type(s, col) == SQLITE_NULL; }

std::string ColumnText(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  return t == nullptr ? std::string()
                      : std::string(reinterpret_cast<const char*>(t),
                                    static_cast<std::size_t>(sqlite3_column_bytes(s, col)));
}

void BindText(sqlite3_stmt* s, int idx, const std::string& text) {
  sqlite3_bind_text(s, idx, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}

/// The tables and columns the readers use; a database without them is not a skein recording.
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

}  // namespace

Recorder::Recorder(const std::string& path, OpenMode mode) : path_(path) {
  if (mode == OpenMode::kReadOnly) {
    OpenReadOnly();
    return;
  }
  const bool exists = std::filesystem::exists(path);
  if (mode == OpenMode::kCreate && exists) {
    throw RecorderError("recording '" + path + "' already exists; remove it or choose another");
  }
  if (mode == OpenMode::kOpen && !exists) {
    throw RecorderError("recording '" + path + "' does not exist");
  }
  sqlite3* raw = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | (mode == OpenMode::kCreate ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  db_.reset(raw);  // a handle is returned even on failure and must be closed
  if (rc != SQLITE_OK) Fail("cannot open");
  sqlite3_extended_result_codes(db_.get(), 1);
  sqlite3_busy_timeout(db_.get(), kBusyTimeoutMs);
  {
    internal::Statement wal = Prepare("PRAGMA journal_mode=WAL");
    if (sqlite3_step(wal.get()) != SQLITE_ROW) Fail("PRAGMA journal_mode=WAL");
    const std::string journal = ColumnText(wal.get(), 0);
    if (journal != "wal") {
      throw RecorderError("recording '" + path_ + "': cannot enable WAL (journal mode is '" +
                          journal + "')");
    }
  }
  Exec("PRAGMA synchronous=NORMAL");
  Exec(kSchema);
  begin_ = Prepare("BEGIN");
  commit_ = Prepare("COMMIT");
  put_meta_ = Prepare("INSERT OR REPLACE INTO meta(key, value) VALUES(?1, ?2)");
  put_state_ = Prepare(kPutState);
  put_input_ = Prepare(kPutInput);
  put_link_ = Prepare(
      "INSERT OR REPLACE INTO links(step, i, j, alive, delay_ij, delay_ji) "
      "VALUES(?1, ?2, ?3, ?4, ?5, ?6)");
  put_event_ = Prepare("INSERT INTO events(t_ns, kind, detail) VALUES(?1, ?2, ?3)");
}

Recorder::~Recorder() {
  try {
    Commit();
  } catch (...) {
    // The destructor must not throw; an uncommitted batch is rolled back on close.
  }
}

void Recorder::Fail(const std::string& what) const {
  throw RecorderError("recording '" + path_ + "': " + what + ": " +
                      (db_ ? sqlite3_errmsg(db_.get()) : "out of memory") +
                      (read_only_ ? " (not a skein recording?); it was left unchanged" : ""));
}

void Recorder::Refuse(const std::string& why) const {
  throw RecorderError("recording '" + path_ + "': the file " + why +
                      ", so it is not a skein recording (skein-ground --db writes one); it was "
                      "left unchanged");
}

// Read-only: an export never writes to its input, so pointing it at the wrong file cannot turn
// that file into a database (kOpen is read-write and creates the schema). The checks before
// sqlite3_open_v2 give a clear message for a missing, empty or non-SQLite file; the schema check
// for another program's database.
void Recorder::OpenReadOnly() {
  read_only_ = true;
  std::error_code ec;
  const auto status = std::filesystem::status(path_, ec);
  if (ec || !std::filesystem::exists(status)) Refuse("does not exist");
  if (!std::filesystem::is_regular_file(status)) Refuse("is not a regular file");
  if (std::filesystem::file_size(path_, ec) == 0 && !ec) Refuse("is empty");
  {
    static constexpr char kMagic[] = "SQLite format 3";  // the 16-byte header of every database
    std::array<char, sizeof(kMagic)> head{};
    std::ifstream in(path_, std::ios::binary);
    if (!in) Refuse("cannot be read");
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    if (in.gcount() != static_cast<std::streamsize>(head.size()) ||
        std::memcmp(head.data(), kMagic, sizeof(kMagic)) != 0) {
      Refuse("is not an SQLite database");
    }
  }
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path_.c_str(), &raw, SQLITE_OPEN_READONLY, nullptr);
  db_.reset(raw);  // a handle is returned even on failure and must be closed
  if (rc != SQLITE_OK) Fail("cannot open read-only");
  sqlite3_busy_timeout(db_.get(), kBusyTimeoutMs);  // a ground station may still be writing it
  for (const auto& [table, columns] : RequiredSchema()) {
    std::set<std::string> have;
    internal::Statement q = Prepare("SELECT name FROM pragma_table_info(?1)");
    sqlite3_bind_text(q.get(), 1, table.c_str(), -1, SQLITE_TRANSIENT);
    int step_rc;
    while ((step_rc = sqlite3_step(q.get())) == SQLITE_ROW) have.insert(ColumnText(q.get(), 0));
    if (step_rc != SQLITE_DONE) Fail("reading the schema");
    if (have.empty()) Refuse("is an SQLite database without skein's '" + table + "' table");
    for (const std::string& col : columns) {
      if (have.count(col) == 0) {
        std::string why = "is an SQLite database whose '" + table;
        why += "' table has no column '";
        why += col;
        why += "'";
        Refuse(why);
      }
    }
  }
}

void Recorder::Exec(const char* sql) const {
  char* err = nullptr;
  if (sqlite3_exec(db_.get(), sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string message = err != nullptr ? err : sqlite3_errmsg(db_.get());
    sqlite3_free(err);
    throw RecorderError("recording '" + path_ + "': " + message);
  }
}

internal::Statement Recorder::Prepare(const char* sql) const {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db_.get(), sql, -1, &raw, nullptr) != SQLITE_OK) {
    Fail(std::string("cannot prepare '") + sql + "'");
  }
  return internal::Statement(raw);
}

void Recorder::StepDone(sqlite3_stmt* s, const char* what) {
  const int rc = sqlite3_step(s);
  const std::string error = rc == SQLITE_DONE ? std::string() : sqlite3_errmsg(db_.get());
  sqlite3_reset(s);
  sqlite3_clear_bindings(s);
  if (rc != SQLITE_DONE) throw RecorderError("recording '" + path_ + "': " + what + ": " + error);
}

void Recorder::BeginBatchIfNeeded() {
  if (read_only_) throw RecorderError("recording '" + path_ + "' is open read-only");
  if (batch_open_) return;
  StepDone(begin_.get(), "BEGIN");
  batch_open_ = true;
}

void Recorder::Commit() {
  if (!batch_open_) return;
  StepDone(commit_.get(), "COMMIT");
  batch_open_ = false;
}

void Recorder::SetMeta(const std::string& key, const std::string& value) {
  BeginBatchIfNeeded();
  sqlite3_stmt* s = put_meta_.get();
  BindText(s, 1, key);
  BindText(s, 2, value);
  StepDone(s, "insert into meta");
}

void Recorder::RecordState(const StateSample& in, double sigma_s) {
  BeginBatchIfNeeded();
  sqlite3_stmt* s = put_state_.get();
  sqlite3_bind_int64(s, 1, in.step);
  sqlite3_bind_int(s, 2, in.agent_id);
  sqlite3_bind_double(s, 3, static_cast<double>(in.step) * sigma_s);
  for (int a = 0; a < 3; ++a) sqlite3_bind_double(s, 4 + a, in.state.pos[a]);
  for (int a = 0; a < 3; ++a) sqlite3_bind_double(s, 7 + a, in.state.vel[a]);
  sqlite3_bind_int64(s, 10, in.source_time_ns);
  sqlite3_bind_int64(s, 11, in.received_ns);
  StepDone(s, "insert into states");
  if (in.step < 1 || !in.has_input) return;  // a step-0 or rejoin state carries no input
  s = put_input_.get();
  const std::int64_t row = in.step - 1;
  sqlite3_bind_int64(s, 1, row);
  sqlite3_bind_int(s, 2, in.agent_id);
  sqlite3_bind_double(s, 3, static_cast<double>(row) * sigma_s);
  for (int a = 0; a < 3; ++a) sqlite3_bind_double(s, 4 + a, in.input[a]);
  sqlite3_bind_int(s, 7, in.internal_delay);
  StepDone(s, "insert input into states");
}

void Recorder::RecordLink(std::int64_t step, int i, int j, bool alive, int delay_ij, int delay_ji) {
  BeginBatchIfNeeded();
  sqlite3_stmt* s = put_link_.get();
  sqlite3_bind_int64(s, 1, step);
  sqlite3_bind_int(s, 2, i);
  sqlite3_bind_int(s, 3, j);
  sqlite3_bind_int(s, 4, alive ? 1 : 0);
  if (alive) {
    sqlite3_bind_int(s, 5, delay_ij);
    sqlite3_bind_int(s, 6, delay_ji);
  }  // else NULL (cleared bindings)
  StepDone(s, "insert into links");
}

void Recorder::RecordEvent(std::int64_t t_ns, const std::string& kind, const std::string& detail) {
  BeginBatchIfNeeded();
  sqlite3_stmt* s = put_event_.get();
  sqlite3_bind_int64(s, 1, t_ns);
  BindText(s, 2, kind);
  BindText(s, 3, detail);
  StepDone(s, "insert into events");
}

std::map<std::string, std::string> Recorder::ReadMeta() const {
  internal::Statement q = Prepare("SELECT key, value FROM meta");
  std::map<std::string, std::string> out;
  int rc;
  while ((rc = sqlite3_step(q.get())) == SQLITE_ROW) {
    out[ColumnText(q.get(), 0)] = ColumnText(q.get(), 1);
  }
  if (rc != SQLITE_DONE) Fail("reading meta");
  return out;
}

void Recorder::ForEachState(const std::function<void(const StoredState&)>& fn) const {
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

void Recorder::ForEachLink(const std::function<void(const StoredLink&)>& fn) const {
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

void Recorder::ForEachEvent(const std::function<void(const StoredEvent&)>& fn) const {
  internal::Statement q = Prepare("SELECT t_ns, kind, detail FROM events ORDER BY rowid");
  sqlite3_stmt* s = q.get();
  int rc;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    fn(StoredEvent{sqlite3_column_int64(s, 0), ColumnText(s, 1), ColumnText(s, 2)});
  }
  if (rc != SQLITE_DONE) Fail("reading events");
}

std::string Recorder::CheckIntegrity() const {
  internal::Statement q = Prepare("PRAGMA integrity_check");
  std::string out;
  int rc;
  while ((rc = sqlite3_step(q.get())) == SQLITE_ROW) {
    if (!out.empty()) out += '\n';
    out += ColumnText(q.get(), 0);
  }
  if (rc != SQLITE_DONE) Fail("PRAGMA integrity_check");
  return out;
}

}  // namespace skein::ground

#pragma once
/// @file
/// The ground station's recording: an SQLite database (WAL mode) of the agents' states, the link
/// status and events of one run, written in one transaction per step batch so that a crash
/// (kill -9) loses at most the batch in progress.
///
/// Schema (agent ids and link ends 1-based, as on the wire and in the CSVs):
/// - `meta(key PRIMARY KEY, value)`: the run's description (RecordingMeta keys below).
/// - `states(step, agent, t_s, x, y, z, vx, vy, vz, ux, uy, uz, internal_delay, source_time_ns,
///   received_ns, PRIMARY KEY(step, agent))`: row (t, i) has xi_i(t) [m, m/s] and u_i(t)
///   [m/s^2] with the internal delay tau_ii(t) [steps] used for it, like row t of skein-sim's
///   states.csv. The wire's AgentState of step s carries xi(s) and u(s-1), so the state of step s
///   fills x..vz, source_time_ns and received_ns of row s, and its input fills ux..internal_delay
///   of row s-1. Input columns are NULL until the next state arrives (always for the last step);
///   x..vz are NULL if only the next state arrived. t_s = step * sigma [s] (logical time).
/// - `links(step, i, j, alive, delay_ij, delay_ji, PRIMARY KEY(step, i, j))`: one row per
///   LinkState of the LinkStatus of `step` (the network draw that produced u(step)); delays in
///   steps, NULL when the link is down.
/// - `events(t_ns, kind, detail)`: t_ns is CLOCK_REALTIME [ns].
///
/// The floating-point state columns are declared without a type (BLOB affinity): SQLite stores
/// integral values of REAL columns as integers, which would turn -0.0 into 0 and break the
/// byte-for-byte comparison of an export with skein-sim's CSV. They still hold SQL reals.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "skein/core/controller.h"

struct sqlite3;
struct sqlite3_stmt;

namespace skein::ground {

/// An SQLite failure; what() names the database and carries sqlite3_errmsg.
class RecorderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Keys of the meta table written by skein_ground.
namespace meta_key {
constexpr const char* kConfigPath = "config_path";
constexpr const char* kScenarioYaml = "scenario_yaml";  ///< full text of the scenario file
constexpr const char* kScenarioName = "scenario_name";
constexpr const char* kNumAgents = "num_agents";
constexpr const char* kSigma = "sigma_s";
constexpr const char* kSteps = "steps";
constexpr const char* kSeed = "seed";
constexpr const char* kMode = "mode";  ///< lockstep | realtime
constexpr const char* kMissionRevision = "mission_revision";
constexpr const char* kMissionStartTimeNs = "mission_start_time_ns";
constexpr const char* kStartedAt = "started_at";  ///< ISO 8601 UTC
constexpr const char* kQosPath = "qos_path";      ///< the QoS file, or "built-in defaults"
}  // namespace meta_key

/// One AgentState as received: xi(step), and u(step - 1) with tau_ii(step - 1).
struct StateSample {
  int agent_id = 0;  ///< 1-based
  std::int64_t step = 0;
  core::AgentState state;
  core::Vec3 input{};               ///< u(step - 1) [m/s^2]; ignored at step 0
  int internal_delay = -1;          ///< tau_ii(step - 1) [steps]; ignored at step 0
  std::int64_t source_time_ns = 0;  ///< the agent's CLOCK_REALTIME when it produced the state
  std::int64_t received_ns = 0;     ///< reception time [ns]
  /// False for a state that no control step produced (a step-0 state, or the first state of an
  /// agent that rejoined mid-mission): its input half is not stored, so row step - 1 keeps its own.
  bool has_input = true;
};

/// One row of the events table, as read back.
struct StoredEvent {
  std::int64_t t_ns = 0;
  std::string kind;
  std::string detail;
};

/// One row of the states table, as read back.
struct StoredState {
  std::int64_t step = 0;
  int agent_id = 0;
  std::optional<core::AgentState> state;  ///< absent if only the next step's state arrived
  std::optional<core::Vec3> input;        ///< u(step)
  std::optional<int> internal_delay;      ///< tau_ii(step)
  std::int64_t source_time_ns = 0;
  std::int64_t received_ns = 0;
};

/// One row of the links table.
struct StoredLink {
  std::int64_t step = 0;
  int i = 0;
  int j = 0;
  bool alive = false;
  int delay_ij = -1;  ///< -1 when down
  int delay_ji = -1;
};

namespace internal {
struct DbCloser {
  void operator()(sqlite3* db) const;
};
struct StatementFinalizer {
  void operator()(sqlite3_stmt* s) const;
};
using Statement = std::unique_ptr<sqlite3_stmt, StatementFinalizer>;
}  // namespace internal

/// Writes and reads one recording. Writes open a transaction (the batch) on first use; Commit()
/// ends it. Not copyable; one thread at a time.
class Recorder {
 public:
  enum class OpenMode {
    kCreate,  ///< a new database; refuses to overwrite an existing file
    kOpen,    ///< an existing recording (read and write)
    /// An existing skein recording, opened SQLITE_OPEN_READONLY and never written (export): a
    /// missing, empty or non-SQLite file, or a database without skein's tables, is refused with
    /// "not a skein recording" and left unchanged. The Record* and SetMeta calls throw.
    kReadOnly,
  };

  /// Opens or creates `path`, sets journal_mode=WAL and synchronous=NORMAL and creates the schema
  /// (kReadOnly: opens it read-only and checks the schema instead).
  /// @throws RecorderError if the file exists (kCreate), is missing (kOpen), is not a skein
  /// recording (kReadOnly) or SQLite fails.
  Recorder(const std::string& path, OpenMode mode);
  /// Commits the open batch (best effort; errors are swallowed).
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  const std::string& path() const { return path_; }

  /// INSERT OR REPLACE into meta (inside the current batch).
  void SetMeta(const std::string& key, const std::string& value);
  /// Stores the state part of `s` in row (s.step, s.agent_id) and, for s.step >= 1, its input
  /// part in row (s.step - 1, s.agent_id). Either half replaces only its own columns, so the
  /// halves may arrive in any order. `sigma_s` gives t_s.
  void RecordState(const StateSample& in, double sigma_s);
  /// INSERT OR REPLACE of one link's state at `step`; the delays are stored only when alive.
  void RecordLink(std::int64_t step, int i, int j, bool alive, int delay_ij, int delay_ji);
  void RecordEvent(std::int64_t t_ns, const std::string& kind, const std::string& detail);

  /// Commits the open batch; a no-op if none is open.
  void Commit();
  bool batch_open() const { return batch_open_; }

  std::map<std::string, std::string> ReadMeta() const;
  /// Rows ordered by (step, agent).
  void ForEachState(const std::function<void(const StoredState&)>& fn) const;
  /// Rows ordered by (step, i, j).
  void ForEachLink(const std::function<void(const StoredLink&)>& fn) const;
  /// Rows in the order they were recorded.
  void ForEachEvent(const std::function<void(const StoredEvent&)>& fn) const;
  /// PRAGMA integrity_check: "ok" for a sound database.
  std::string CheckIntegrity() const;

 private:
  void Exec(const char* sql) const;
  internal::Statement Prepare(const char* sql) const;
  void BeginBatchIfNeeded();
  void StepDone(sqlite3_stmt* s, const char* what);
  void OpenReadOnly();
  [[noreturn]] void Fail(const std::string& what) const;
  [[noreturn]] void Refuse(const std::string& why) const;

  std::string path_;
  std::unique_ptr<sqlite3, internal::DbCloser> db_;  // declared first: closed last
  internal::Statement begin_, commit_, put_meta_, put_state_, put_input_, put_link_, put_event_;
  bool batch_open_ = false;
  bool read_only_ = false;
};

}  // namespace skein::ground

#pragma once
/// @file
/// Export of a recording to skein-sim's CSV format (skein/cli/run_output.h), so that a lockstep
/// recording can be diffed against `skein-sim --out`.

#include <cstdint>
#include <string>

namespace skein::ground {

/// What ExportRecording wrote.
struct ExportResult {
  std::string states_path;
  std::string links_path;
  std::int64_t state_rows = 0;
  std::int64_t link_rows = 0;
};

/// Writes `out_dir`/states.csv and `out_dir`/links.csv (creating the directory) from the recording
/// at `db_path`, for steps 0 .. steps - 1 as skein-sim does, with steps from the meta table (the
/// run's count) or else the scenario (the recorded state of step `steps`
/// only supplies the last row's input). The reference r(t) and the error e = x - r are recomputed
/// with core::ReferenceModel from the scenario text stored in the recording's meta. Rows whose
/// state never arrived are left out; an input that never arrived is written as empty fields.
/// Links follow the scenario's edge order and orientation (delays swapped if the recording has
/// the link the other way round); links outside the base graph follow, ordered by (i, j).
/// The recording is opened read-only and never modified. A file that is not a skein recording
/// (missing, empty, not SQLite, or SQLite without the meta/states/links tables and their columns)
/// is refused before anything is written.
/// @throws RecorderError for such a file and on database errors, config::ConfigError if the stored
/// scenario does not
///   parse, std::runtime_error if the recording has no scenario or a file cannot be written.
ExportResult ExportRecording(const std::string& db_path, const std::string& out_dir);

}  // namespace skein::ground

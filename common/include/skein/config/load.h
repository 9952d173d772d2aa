#pragma once
/// @file
/// Loading and validating a scenario YAML file into a core::SwarmSpec, with errors that name the
/// file, line, column and key path (schema: config/README.md). The only place yaml-cpp is used.

#include <cstdint>
#include <stdexcept>
#include <string>

#include "skein/core/swarm_spec.h"

namespace skein::config {

/// A scenario file that cannot be read, is not valid YAML, or breaks the schema. what() is
/// `SOURCE:LINE:COL: KEY.PATH: reason`; `:LINE:COL` is left out when the position is unknown and
/// `KEY.PATH: ` when the error is not about one key (e.g. a missing file or a YAML syntax error).
class ConfigError : public std::runtime_error {
 public:
  /// @param line, column 1-based, or 0 when unknown.
  ConfigError(std::string source, int line, int column, std::string key_path, std::string reason);

  const std::string& source() const { return source_; }
  int line() const { return line_; }      ///< 1-based; 0 if unknown
  int column() const { return column_; }  ///< 1-based; 0 if unknown
  /// e.g. `delays.internal.default.kind`, `formation.offsets[2]`; empty for file-level errors.
  const std::string& key_path() const { return key_path_; }
  const std::string& reason() const { return reason_; }

 private:
  std::string source_;
  int line_;
  int column_;
  std::string key_path_;
  std::string reason_;
};

/// Reads and validates the scenario file at `path`. Agent ids 1..N in the file become 0-based.
/// @throws ConfigError if the file is missing or unreadable, or on any syntax or schema error.
core::SwarmSpec LoadSwarmSpec(const std::string& path);

/// As LoadSwarmSpec, from text in memory; `source_name` stands for the file name in messages.
/// @throws ConfigError on any syntax or schema error.
core::SwarmSpec ParseSwarmSpec(const std::string& yaml_text, const std::string& source_name);

/// Sets spec->steps from a command line's `option` (e.g. "--steps"), within the limits the file's
/// `steps` has (1..core::kMaxSteps, and core::MaxSteps(*spec) for the output size).
/// @throws ConfigError naming `option` and the limit.
void OverrideSteps(std::int64_t steps, const std::string& option, core::SwarmSpec* spec);

}  // namespace skein::config

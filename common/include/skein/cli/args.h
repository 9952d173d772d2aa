#pragma once
/// @file
/// A small command-line parser for skein's tools: --flag, --key value, --key=value, --help.

#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace skein::cli {

/// Thrown for a malformed command line; the tool prints it with its usage and exits 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One option a tool accepts.
struct OptionSpec {
  std::string name;  ///< without the leading "--"
  std::string help;
  bool takes_value = true;
  std::string default_value;  ///< shown in --help; empty for none
};

/// Parsed options. Lookups of names not declared in the spec throw std::logic_error.
class Args {
 public:
  /// @throws UsageError for unknown options, missing values or stray positional arguments.
  Args(int argc, const char* const* argv, std::string program, std::string summary,
       std::vector<OptionSpec> options);

  bool help_requested() const { return help_; }
  std::string Usage() const;

  bool Has(const std::string& name) const;
  std::optional<std::string> Get(const std::string& name) const;
  std::string GetOr(const std::string& name, const std::string& fallback) const;
  /// @throws UsageError if present but not a number.
  double GetDouble(const std::string& name, double fallback) const;
  long long GetInt(const std::string& name, long long fallback) const;
  /// @throws UsageError if absent.
  std::string Require(const std::string& name) const;

 private:
  const OptionSpec& Find(const std::string& name) const;

  std::string program_;
  std::string summary_;
  std::vector<OptionSpec> options_;
  std::map<std::string, std::string> values_;
  bool help_ = false;
};

}  // namespace skein::cli

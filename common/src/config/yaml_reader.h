#pragma once
/// @file
/// Private to skein_config: strict reading of a yaml-cpp tree, shared by the scenario loader
/// (load.cc) and the DDS settings loader (qos.cc). Every failure throws ConfigError with the
/// message `SOURCE:LINE:COL: KEY.PATH: reason` (skein/config/load.h).
///
/// The rules are the same for every file: keys are plain names from an allowed list and appear at
/// most once per map (yaml-cpp keeps duplicate keys in the tree, so CheckKeys rejects them),
/// numbers and integers and booleans and enum names are plain (unquoted) scalars, numbers are
/// finite.

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "skein/config/load.h"

namespace skein::config::internal {

using Names = std::vector<std::string_view>;

/// A YAML value together with its key path and the best position to report for it.
struct Item {
  YAML::Node node;
  std::string path;
  YAML::Mark mark;
};

/// `path.key`, or `key` at the top level.
std::string Join(const std::string& path, const std::string& key);
/// `path[i]`.
std::string Index(const std::string& path, std::size_t i);
/// `a, b, c`.
std::string List(const Names& names);

/// True for a scalar written without quotes (yaml-cpp gives quoted scalars the tag "!").
bool IsPlainScalar(const YAML::Node& node);
/// What a value is, for "expected X, found Y" messages: `'abc'`, `the quoted string "abc"`,
/// `a sequence of 2 item(s)`, `a map`, `null`.
std::string Describe(const YAML::Node& node);
/// A number as `operator<<` writes it (0.2, -1, 1e+20).
std::string FormatDouble(double value);

/// True for `a.b.c.d` with four decimal parts 0..255 and no leading zeros (which some resolvers
/// read as octal): an IPv4 address as the QoS and host files take it.
bool IsDottedQuad(const std::string& text);
/// Parses all of `text` as a decimal integer: std::errc() on success, result_out_of_range if it
/// does not fit, invalid_argument otherwise (including trailing characters).
std::errc ParseWhole(const std::string& text, std::int64_t& value);
std::errc ParseWhole(const std::string& text, std::uint64_t& value);

/// Throws ConfigError at `mark` (its line and column when known, else none).
[[noreturn]] void ThrowAt(const std::string& source, const YAML::Mark& mark,
                          const std::string& key_path, const std::string& reason);

/// The whole content of the file at `path`; `what` names it in errors ("scenario file").
/// @throws ConfigError if it does not exist, is a directory, or cannot be read.
std::string ReadFile(const std::string& path, const std::string& what);

/// Parses `text` as exactly one YAML document (a null node for empty text).
/// @throws ConfigError `SOURCE:LINE:COL: YAML syntax error: ...`, or for several documents.
YAML::Node ParseDocument(const std::string& text, const std::string& source_name);

/// The item for a document's root node (path "", no position if the document is empty).
Item RootItem(const YAML::Node& root);

/// Reads values out of the tree of one source; every failure throws ConfigError.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  // ---- Errors ----------------------------------------------------------------------------------

  [[noreturn]] void Fail(const YAML::Mark& mark, const std::string& path,
                         const std::string& reason) const;
  [[noreturn]] void Fail(const Item& item, const std::string& reason) const;

  // ---- Structure -------------------------------------------------------------------------------

  void ExpectMap(const Item& item) const;

  /// Requires a map whose keys are distinct plain names from `allowed`. `context` (e.g. "for
  /// formation kind 'line'") is added to the reason of an unknown key.
  void CheckKeys(const Item& map, const Names& allowed, const std::string& context = "") const;

  /// The value under `key` in a map already checked by CheckKeys, or nullopt if absent.
  std::optional<Item> Find(const Item& map, const std::string& key) const;

  /// As Find, failing with "required key 'KEY' is missing" if absent.
  Item Require(const Item& map, const std::string& key) const;

  /// The items of a sequence; `what` describes one item, for the error message.
  std::vector<Item> Elements(const Item& seq, const std::string& what) const;

  // ---- Scalars ---------------------------------------------------------------------------------

  /// The text of a plain scalar; anything else fails with "expected `expected`, found ...".
  const std::string& PlainScalar(const Item& item, const std::string& expected) const;

  /// Any scalar, quoted or not.
  std::string String(const Item& item) const;

  bool Bool(const Item& item) const;

  /// A finite number; `expected` describes it in the message for a value that is not a number.
  double Number(const Item& item, const std::string& expected = "a number") const;
  double Positive(const Item& item) const;     ///< > 0
  double NonNegative(const Item& item) const;  ///< >= 0
  double Probability(const Item& item) const;  ///< in [0, 1]
  /// A number in [lo, hi]: "must be >= lo, got X" / "must be <= hi, got X", followed by
  /// " (`limit`)" when `limit` says what the bound is (e.g. "the limit on positions").
  double NumberIn(const Item& item, double lo, double hi, const std::string& limit = "") const;

  /// A decimal integer that fits in 64 bits; `expected` describes it for a non-integer.
  std::int64_t Integer(const Item& item, const std::string& expected = "an integer") const;
  /// An integer in [lo, hi] ("must be >= lo, got X" / "must be <= hi, got X").
  std::int64_t IntegerIn(const Item& item, std::int64_t lo, std::int64_t hi,
                         const std::string& limit = "") const;
  int Int(const Item& item, int lo, int hi = std::numeric_limits<int>::max()) const;
  std::uint64_t Unsigned(const Item& item) const;

  /// The index in `names` of a plain scalar naming one of them; otherwise fails with
  /// "unknown WHAT 'x' (allowed: a, b)" (or "expected one of a, b, found ..." for a non-name).
  std::size_t OneOf(const Item& item, const Names& names, const std::string& what) const;

  /// As OneOf, mapping each name to an enum value.
  template <typename E>
  E Enum(const Item& item, std::initializer_list<std::pair<std::string_view, E>> choices,
         const std::string& what) const {
    Names names;
    for (const auto& choice : choices) names.push_back(choice.first);
    return (choices.begin() + OneOf(item, names, what))->second;
  }

  /// The `kind` of a map section: one of `kinds`, or `fallback` if the key is absent and fallback
  /// is set (else "required key 'kind' is missing").
  std::string Kind(const Item& map, const Names& kinds, const char* fallback) const;

 private:
  std::string source_;
};

}  // namespace skein::config::internal

#include "yaml_reader.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/eventhandler.h>

namespace skein::config::internal {
namespace {

template <typename T>
std::errc ParseWholeImpl(const std::string& text, T& value) {
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc::result_out_of_range) return ec;
  if (ec != std::errc() || end != text.data() + text.size()) return std::errc::invalid_argument;
  return std::errc();
}

}  // namespace

std::string Join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string List(const Names& names) {
  std::string out;
  for (std::string_view name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool IsPlainScalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "null";
    case YAML::NodeType::Scalar:
      if (!IsPlainScalar(node)) return "the quoted string \"" + node.Scalar() + "\"";
      return "'" + node.Scalar() + "'";
    case YAML::NodeType::Sequence:
      return "a sequence of " + std::to_string(node.size()) + " item(s)";
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

std::string FormatDouble(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

bool IsDottedQuad(const std::string& text) {
  int parts = 0;
  std::size_t i = 0;
  while (true) {
    const std::size_t start = i;
    int value = 0;
    while (i < text.size() && text[i] >= '0' && text[i] <= '9' && i - start < 3) {
      value = value * 10 + (text[i] - '0');
      ++i;
    }
    const std::size_t digits = i - start;
    if (digits == 0 || value > 255 || (digits > 1 && text[start] == '0')) return false;
    ++parts;
    if (i == text.size()) return parts == 4;
    if (text[i] != '.' || parts == 4) return false;
    ++i;
  }
}

std::errc ParseWhole(const std::string& text, std::int64_t& value) {
  return ParseWholeImpl(text, value);
}

std::errc ParseWhole(const std::string& text, std::uint64_t& value) {
  return ParseWholeImpl(text, value);
}

void ThrowAt(const std::string& source, const YAML::Mark& mark, const std::string& key_path,
             const std::string& reason) {
  const bool known = !mark.is_null() && mark.line >= 0;
  throw ConfigError(source, known ? mark.line + 1 : 0, known ? mark.column + 1 : 0, key_path,
                    reason);
}

std::string ReadFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw ConfigError(path, 0, 0, "", "cannot open " + what + ": no such file");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path, 0, 0, "", "cannot read " + what + ": it is a directory");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ConfigError(
        path, 0, 0, "",
        "cannot open " + what + ": " + (errno != 0 ? std::strerror(errno) : "unreadable"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ConfigError(path, 0, 0, "", "cannot read " + what);
  return text.str();
}

namespace {

// Counts documents without building them (see ParseDocument).
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

}  // namespace

YAML::Node ParseDocument(const std::string& text, const std::string& source_name) {
  try {
    // Not YAML::LoadAll: yaml-cpp 0.7 never returns from it on a stray ',' (the text ","; found
    // by tests/fuzz, jbeder/yaml-cpp#1040), its parser reporting empty documents forever.
    // Counting stops at the second document.
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    int documents = 0;
    while (documents < 2 && parser.HandleNextDocument(counter)) ++documents;
    if (documents > 1) {
      throw ConfigError(source_name, 0, 0, "", "expected one YAML document, found more");
    }
    return documents == 0 ? YAML::Node() : YAML::Load(text);
  } catch (const YAML::Exception& e) {
    ThrowAt(source_name, e.mark, "", "YAML syntax error: " + e.msg);
  }
}

Item RootItem(const YAML::Node& root) {
  return Item{root, "", root.IsNull() ? YAML::Mark::null_mark() : root.Mark()};
}

// ---- Reader: errors ----------------------------------------------------------------------------

void Reader::Fail(const YAML::Mark& mark, const std::string& path,
                  const std::string& reason) const {
  ThrowAt(source_, mark, path, reason);
}

void Reader::Fail(const Item& item, const std::string& reason) const {
  Fail(item.mark, item.path, reason);
}

// ---- Reader: structure -------------------------------------------------------------------------

void Reader::ExpectMap(const Item& item) const {
  if (!item.node.IsMap()) Fail(item, "expected a map, found " + Describe(item.node));
}

void Reader::CheckKeys(const Item& map, const Names& allowed, const std::string& context) const {
  ExpectMap(map);
  std::set<std::string> seen;
  for (const auto& entry : map.node) {
    const YAML::Node key = entry.first;
    if (!key.IsScalar()) {
      Fail(key.Mark(), map.path, "a key must be a name, found " + Describe(key));
    }
    const std::string& name = key.Scalar();
    const std::string path = Join(map.path, name);
    bool known = false;
    for (std::string_view a : allowed) known = known || a == name;
    if (!known) {
      Fail(key.Mark(), path,
           "unknown key '" + name + "'" + (context.empty() ? "" : " " + context) +
               " (allowed: " + List(allowed) + ")");
    }
    if (!seen.insert(name).second) Fail(key.Mark(), path, "duplicate key '" + name + "'");
  }
}

std::optional<Item> Reader::Find(const Item& map, const std::string& key) const {
  for (const auto& entry : map.node) {
    const YAML::Node name = entry.first;
    const YAML::Node value = entry.second;
    if (name.IsScalar() && name.Scalar() == key) {
      // A null value (`key:` with nothing after it) has no useful mark of its own.
      const YAML::Mark mark = value.IsNull() ? name.Mark() : value.Mark();
      return Item{value, Join(map.path, key), mark};
    }
  }
  return std::nullopt;
}

Item Reader::Require(const Item& map, const std::string& key) const {
  if (auto item = Find(map, key)) return *item;
  Fail(map.mark, Join(map.path, key), "required key '" + key + "' is missing");
}

std::vector<Item> Reader::Elements(const Item& seq, const std::string& what) const {
  if (!seq.node.IsSequence()) {
    Fail(seq, "expected a sequence of " + what + ", found " + Describe(seq.node));
  }
  std::vector<Item> out;
  for (std::size_t i = 0; i < seq.node.size(); ++i) {
    const YAML::Node child = seq.node[i];
    out.push_back(Item{child, Index(seq.path, i), child.IsNull() ? seq.mark : child.Mark()});
  }
  return out;
}

// ---- Reader: scalars ---------------------------------------------------------------------------

const std::string& Reader::PlainScalar(const Item& item, const std::string& expected) const {
  if (!IsPlainScalar(item.node)) {
    Fail(item, "expected " + expected + ", found " + Describe(item.node));
  }
  return item.node.Scalar();
}

std::string Reader::String(const Item& item) const {
  if (!item.node.IsScalar()) Fail(item, "expected a string, found " + Describe(item.node));
  return item.node.Scalar();
}

bool Reader::Bool(const Item& item) const {
  PlainScalar(item, "true or false");
  bool value = false;
  if (!YAML::convert<bool>::decode(item.node, value)) {
    Fail(item, "expected true or false, found " + Describe(item.node));
  }
  return value;
}

double Reader::Number(const Item& item, const std::string& expected) const {
  PlainScalar(item, expected);
  double value = 0.0;
  if (!YAML::convert<double>::decode(item.node, value)) {
    Fail(item, "expected " + expected + ", found " + Describe(item.node));
  }
  if (!std::isfinite(value)) Fail(item, "expected a finite number, found " + Describe(item.node));
  return value;
}

double Reader::Positive(const Item& item) const {
  const double value = Number(item);
  if (!(value > 0.0)) Fail(item, "must be > 0, got " + FormatDouble(value));
  return value;
}

double Reader::NonNegative(const Item& item) const {
  const double value = Number(item);
  if (value < 0.0) Fail(item, "must be >= 0, got " + FormatDouble(value));
  return value;
}

double Reader::Probability(const Item& item) const {
  const double value = Number(item);
  if (value < 0.0 || value > 1.0) {
    Fail(item, "a probability must be in [0, 1], got " + FormatDouble(value));
  }
  return value;
}

double Reader::NumberIn(const Item& item, double lo, double hi, const std::string& limit) const {
  const double value = Number(item);
  const std::string why = limit.empty() ? "" : " (" + limit + ")";
  if (value < lo)
    Fail(item, "must be >= " + FormatDouble(lo) + ", got " + FormatDouble(value) + why);
  if (value > hi)
    Fail(item, "must be <= " + FormatDouble(hi) + ", got " + FormatDouble(value) + why);
  return value;
}

std::int64_t Reader::Integer(const Item& item, const std::string& expected) const {
  const std::string& text = PlainScalar(item, expected);
  std::int64_t value = 0;
  const std::errc ec = ParseWhole(text, value);
  if (ec == std::errc::result_out_of_range) Fail(item, "integer '" + text + "' is out of range");
  if (ec != std::errc()) Fail(item, "expected " + expected + ", found " + Describe(item.node));
  return value;
}

std::int64_t Reader::IntegerIn(const Item& item, std::int64_t lo, std::int64_t hi,
                               const std::string& limit) const {
  const std::int64_t value = Integer(item);
  const std::string& text = item.node.Scalar();
  const std::string why = limit.empty() ? "" : " (" + limit + ")";
  if (value < lo) Fail(item, "must be >= " + std::to_string(lo) + ", got " + text + why);
  if (value > hi) Fail(item, "must be <= " + std::to_string(hi) + ", got " + text + why);
  return value;
}

int Reader::Int(const Item& item, int lo, int hi) const {
  return static_cast<int>(IntegerIn(item, lo, hi));
}

std::uint64_t Reader::Unsigned(const Item& item) const {
  const std::string& text = PlainScalar(item, "a non-negative integer");
  std::uint64_t value = 0;
  const std::errc ec = ParseWhole(text, value);
  if (ec == std::errc::result_out_of_range) Fail(item, "integer '" + text + "' is out of range");
  if (ec != std::errc()) {
    Fail(item, "expected a non-negative integer, found " + Describe(item.node));
  }
  return value;
}

std::size_t Reader::OneOf(const Item& item, const Names& names, const std::string& what) const {
  const std::string& name = PlainScalar(item, "one of " + List(names));
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return i;
  }
  Fail(item, "unknown " + what + " '" + name + "' (allowed: " + List(names) + ")");
}

std::string Reader::Kind(const Item& map, const Names& kinds, const char* fallback) const {
  ExpectMap(map);
  const std::optional<Item> item = Find(map, "kind");
  if (!item) {
    if (fallback != nullptr) return fallback;
    Fail(map.mark, Join(map.path, "kind"), "required key 'kind' is missing");
  }
  return std::string(kinds[OneOf(*item, kinds, "kind")]);
}

}  // namespace skein::config::internal

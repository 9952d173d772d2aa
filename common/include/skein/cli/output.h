#pragma once
/// @file
/// A minimal streaming JSON writer for the tools' --json output (objects, arrays, numbers,
/// strings, booleans; non-finite numbers are written as null).

#include <ostream>
#include <string>
#include <vector>

namespace skein::cli {

/// Writes one JSON document. Usage: w.BeginObject(); w.Key("a"); w.Number(1); w.EndObject();
class JsonWriter {
 public:
  explicit JsonWriter(std::ostream& os) : os_(os) {}
  JsonWriter(const JsonWriter&) = delete;
  JsonWriter& operator=(const JsonWriter&) = delete;

  void BeginObject();
  void EndObject();
  void BeginArray();
  void EndArray();
  void Key(const std::string& key);
  void Number(double value);
  void Integer(long long value);
  void String(const std::string& value);
  void Bool(bool value);
  void Null();

 private:
  void Separate();
  void WriteEscaped(const std::string& value);
  std::ostream& os_;
  std::vector<bool> first_;  // per open container: no element written yet
  bool after_key_ = false;
};

}  // namespace skein::cli

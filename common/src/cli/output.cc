#include "skein/cli/output.h"

#include <cmath>
#include <cstdio>

namespace skein::cli {

void JsonWriter::Separate() {
  if (after_key_) {
    after_key_ = false;
    return;
  }
  if (!first_.empty()) {
    if (!first_.back()) os_ << ',';
    first_.back() = false;
  }
}

void JsonWriter::BeginObject() {
  Separate();
  os_ << '{';
  first_.push_back(true);
}
void JsonWriter::EndObject() {
  first_.pop_back();
  os_ << '}';
  if (first_.empty()) os_ << '\n';
}
void JsonWriter::BeginArray() {
  Separate();
  os_ << '[';
  first_.push_back(true);
}
void JsonWriter::EndArray() {
  first_.pop_back();
  os_ << ']';
}
void JsonWriter::Key(const std::string& key) {
  Separate();
  WriteEscaped(key);
  os_ << ':';
  after_key_ = true;
}
void JsonWriter::Number(double value) {
  Separate();
  if (!std::isfinite(value)) {
    os_ << "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", value);
  os_ << buf;
}
void JsonWriter::Integer(long long value) {
  Separate();
  os_ << value;
}
void JsonWriter::String(const std::string& value) {
  Separate();
  WriteEscaped(value);
}
void JsonWriter::WriteEscaped(const std::string& value) {
  os_ << '"';
  for (const char c : value) {
    switch (c) {
      case '"':
        os_ << "\\\"";
        break;
      case '\\':
        os_ << "\\\\";
        break;
      case '\n':
        os_ << "\\n";
        break;
      case '\t':
        os_ << "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          os_ << buf;
        } else {
          os_ << c;
        }
    }
  }
  os_ << '"';
}
void JsonWriter::Bool(bool value) {
  Separate();
  os_ << (value ? "true" : "false");
}
void JsonWriter::Null() {
  Separate();
  os_ << "null";
}

}  // namespace skein::cli

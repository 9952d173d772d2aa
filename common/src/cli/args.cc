#include "skein/cli/args.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace skein::cli {

Args::Args(int argc, const char* const* argv, std::string program, std::string summary,
           std::vector<OptionSpec> options)
    : program_(std::move(program)), summary_(std::move(summary)), options_(std::move(options)) {
  for (int k = 1; k < argc; ++k) {
    std::string arg = argv[k];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
    std::string name = arg.substr(2);
    std::optional<std::string> value;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
    }
    const OptionSpec* spec = nullptr;
    for (const auto& o : options_) {
      if (o.name == name) spec = &o;
    }
    if (spec == nullptr) throw UsageError("unknown option '--" + name + "'");
    if (spec->takes_value && !value) {
      if (k + 1 >= argc) throw UsageError("option '--" + name + "' needs a value");
      value = argv[++k];
    }
    if (!spec->takes_value && value) throw UsageError("option '--" + name + "' takes no value");
    values_[name] = value.value_or("");
  }
}

std::string Args::Usage() const {
  std::ostringstream os;
  os << "usage: " << program_ << " [options]\n" << summary_ << "\n\noptions:\n";
  for (const auto& o : options_) {
    std::string left = "  --" + o.name + (o.takes_value ? " VALUE" : "");
    if (left.size() < 28) left.resize(28, ' ');
    os << left << ' ' << o.help;
    if (!o.default_value.empty()) os << " (default: " << o.default_value << ")";
    os << '\n';
  }
  os << "  --help                       show this help\n";
  return os.str();
}

const OptionSpec& Args::Find(const std::string& name) const {
  for (const auto& o : options_) {
    if (o.name == name) return o;
  }
  throw std::logic_error("Args: undeclared option " + name);
}

bool Args::Has(const std::string& name) const {
  Find(name);
  return values_.count(name) > 0;
}

std::optional<std::string> Args::Get(const std::string& name) const {
  Find(name);
  const auto it = values_.find(name);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string Args::GetOr(const std::string& name, const std::string& fallback) const {
  return Get(name).value_or(fallback);
}

double Args::GetDouble(const std::string& name, double fallback) const {
  const auto v = Get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v->c_str(), &end);
  if (v->empty() || *end != '\0' || !std::isfinite(d)) {
    throw UsageError("option '--" + name + "' expects a number, got '" + *v + "'");
  }
  return d;
}

long long Args::GetInt(const std::string& name, long long fallback) const {
  const auto v = Get(name);
  if (!v) return fallback;
  char* end = nullptr;
  const long long d = std::strtoll(v->c_str(), &end, 10);
  if (v->empty() || *end != '\0') {
    throw UsageError("option '--" + name + "' expects an integer, got '" + *v + "'");
  }
  return d;
}

std::string Args::Require(const std::string& name) const {
  const auto v = Get(name);
  if (!v) throw UsageError("option '--" + name + "' is required");
  return *v;
}

}  // namespace skein::cli

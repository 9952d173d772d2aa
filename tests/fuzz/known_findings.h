#pragma once
// Findings of these fuzz targets that are reported but not fixed yet (tests/fuzz/README.md,
// "Known findings"). By default the targets step around them so a run keeps looking for new
// ones; SKEIN_FUZZ_STRICT=1 in the environment turns the workarounds off to reproduce them.

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

namespace skein::fuzz {

inline bool Strict() {
  static const bool strict = [] {
    const char* v = std::getenv("SKEIN_FUZZ_STRICT");
    return v != nullptr && std::strcmp(v, "1") == 0;
  }();
  return strict;
}

// Counts documents without building them.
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

// Known finding F1: yaml-cpp 0.7's YAML::LoadAll never returns (and grows without bound) on a
// stray ',' such as the text "," (jbeder/yaml-cpp#1040, fixed upstream by #1319), and the
// loaders' ParseDocument (common/src/config/yaml_reader.cc) calls LoadAll. Its parser then
// reports a new empty document forever; counting at most two documents stops. Returns true when
// the text has more than one document (or a YAML error), i.e. when the loader would hang or
// reject the text anyway, so the target can skip it.
inline bool SkipForYamlCppLoadAllHang(const std::string& text) {
  if (Strict()) return false;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    int documents = 0;
    while (documents < 2 && parser.HandleNextDocument(counter)) ++documents;
    return documents >= 2;
  } catch (const YAML::Exception&) {
    return false;  // the loader reports the syntax error itself: fuzz it
  }
}

}  // namespace skein::fuzz

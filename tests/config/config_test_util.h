#pragma once
// What the loader tests share: where the shipped files are, and the check that a scenario is
// refused with a message matching a pattern.

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "skein/config/load.h"

namespace skein::config::testing {

inline const std::string kConfigDir = SKEIN_CONFIG_DIR;
inline const std::string kDataDir = SKEIN_TEST_DATA_DIR;
inline constexpr char kScenarioSource[] = "scenario.yaml";

/// A scenario file shipped in config/.
inline core::SwarmSpec LoadShippedScenario(const std::string& file) {
  return LoadSwarmSpec(kConfigDir + "/" + file);
}

/// Parses scenario `text` and expects a ConfigError whose message matches `pattern` (ECMAScript).
inline void ExpectScenarioError(const std::string& text, const std::string& pattern) {
  try {
    ParseSwarmSpec(text, kScenarioSource);
    ADD_FAILURE() << "expected ConfigError matching /" << pattern << "/ for:\n" << text;
  } catch (const ConfigError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex(pattern)))
        << "message: " << e.what() << "\npattern: " << pattern;
  }
}

}  // namespace skein::config::testing

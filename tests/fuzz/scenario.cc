// libFuzzer target: the scenario loader (config::ParseSwarmSpec) on arbitrary text. Its contract
// is that malformed input throws ConfigError and nothing else; anything else escaping, a crash, a
// sanitizer report or a huge allocation is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "skein/config/load.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const skein::core::SwarmSpec spec = skein::config::ParseSwarmSpec(text, "fuzz.yaml");
    (void)spec;
  } catch (const skein::config::ConfigError&) {
    // The documented way to reject a file.
  }
  return 0;
}

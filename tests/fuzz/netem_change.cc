// libFuzzer target: the netem change loader (config::ParseNetemChange) on arbitrary text. Only
// ConfigError may escape; an accepted change respects the schema in netem_change.h.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "skein/config/load.h"
#include "skein/config/netem_change.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const skein::config::NetemChange c = skein::config::ParseNetemChange(text, "fuzz_change.yaml");
    // "at least one change required"; p is a probability.
    if (!c.p && !c.t_m_s && !c.tau_max_steps && !c.links) std::abort();
    if (c.p && !(*c.p >= 0.0 && *c.p <= 1.0)) std::abort();
    if (c.links) {
      for (const auto& e : *c.links) {
        if (e.i < 0 || e.j < 0) std::abort();  // 0-based after loading
      }
    }
  } catch (const skein::config::ConfigError&) {
  }
  return 0;
}

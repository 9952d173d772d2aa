#pragma once
/// @file
/// Options every DDS process shares (--config, --qos, --domain) and loading them.

#include <vector>

#include "skein/cli/args.h"
#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::cli {

/// --config, --qos, --domain.
std::vector<OptionSpec> CommonDdsOptions();

/// The QoS file: --qos if given, else $SKEIN_QOS, else built-in defaults; --domain overrides the
/// domain id (per-host or per-test override).
/// @throws config::ConfigError for a bad file, UsageError for a bad --domain.
config::DdsSettings LoadDdsFromArgs(const Args& args);

}  // namespace skein::cli

#pragma once
/// @file
/// Options every DDS process shares (--config, --qos, --domain; --rt-priority for the periodic
/// ones) and loading them.

#include <string>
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

/// --rt-priority for a process whose realtime `loop` (e.g. "control loop") can run under
/// SCHED_FIFO; see UseRealtimePriority.
OptionSpec RealtimePriorityOption(const std::string& loop);
/// --rt-priority's value, 0 (off) if not given. @throws UsageError outside 0..99.
int GetRealtimePriority(const Args& args);

}  // namespace skein::cli

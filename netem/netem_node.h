#pragma once
// The netem process shell: relays agents' states to their neighbours through the link model and
// the delay model (core::LinkRelay, core::NetworkProcess), in lockstep (netem is the clock) or in
// real time (samples held for real durations). No maths here.

#include <string>

#include "skein/config/qos.h"
#include "skein/core/swarm_spec.h"

namespace skein::netem {

struct NetemOptions {
  bool realtime = false;
  bool continuous_delay = false;    ///< realtime: delay uniform in [0, t_max] seconds, not steps
  double startup_timeout_s = 60.0;  ///< wait for every agent's first state
  double agent_timeout_s = 3.0;     ///< lockstep: a live agent silent this long is presumed dead
  std::string stats_json;           ///< write throughput/latency statistics here
  int rt_priority = 0;              ///< realtime: SCHED_FIFO priority of the relay loop (0: off)
};

int RunNetem(const core::SwarmSpec& spec, const config::DdsSettings& dds, const NetemOptions& opt);

/// `skein_netem --set F`: publishes a runtime change and waits until netem has matched it.
int PublishChange(const std::string& change_file, const config::DdsSettings& dds);

}  // namespace skein::netem

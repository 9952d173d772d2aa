#include "netem/reconfiguration.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "skein/core/topology.h"

namespace skein::netem {

ReconfigurationResult ApplyNetemChange(const config::NetemChange& change, int max_tau_steps,
                                       NetworkSettings* settings) {
  NetworkSettings next = *settings;
  std::string what;
  const auto add = [&](const std::string& part) { what += (what.empty() ? "" : ", ") + part; };
  const auto refuse = [](std::string why) {
    return ReconfigurationResult{false, "", std::move(why)};
  };
  if (change.p) {
    if (!(*change.p >= 0.0 && *change.p <= 1.0)) {
      return refuse(fmt::format("p = {} is not a probability in [0, 1]", *change.p));
    }
    next.spec.link.kind = core::LinkModelSpec::Kind::kBernoulli;
    next.spec.link.p = *change.p;
    add(fmt::format("p = {}", *change.p));
  }
  if (change.tau_max_steps) {
    if (*change.tau_max_steps < 0) {
      return refuse(fmt::format("tau_max = {} is negative", *change.tau_max_steps));
    }
    const int tau = std::min(*change.tau_max_steps, max_tau_steps);
    next.spec.delays.t_m_s = tau * next.spec.sigma_s;
    next.spec.delays.internal_default = {core::DelaySpec::Kind::kUniform, 0};
    next.spec.delays.internal_per_agent.clear();
    next.spec.delays.channel_default = {core::DelaySpec::Kind::kUniform, 0};
    next.spec.delays.channel_per_link.clear();
    add(fmt::format("delays uniform on {{0..{}}}", tau));
    if (tau < *change.tau_max_steps) {
      add(fmt::format("tau_max {} capped at netem's history of {} steps", *change.tau_max_steps,
                      max_tau_steps));
    }
  }
  if (change.t_m_s) {
    if (!(std::isfinite(*change.t_m_s) && *change.t_m_s >= 0.0)) {
      return refuse(fmt::format("t_m = {} s is not a finite delay >= 0", *change.t_m_s));
    }
    next.drop_above_s = *change.t_m_s;
    add(fmt::format("drop above t_m = {} s", *change.t_m_s));
  }
  if (change.links) {
    try {
      core::Topology check(next.spec.num_agents, *change.links);
    } catch (const std::invalid_argument& e) {
      return refuse(std::string("links: ") + e.what());
    }
    next.spec.edges = *change.links;
    next.spec.delays.channel_per_link.clear();
    add(fmt::format("{} links", change.links->size()));
  }
  *settings = std::move(next);
  return {true, what, ""};
}

}  // namespace skein::netem

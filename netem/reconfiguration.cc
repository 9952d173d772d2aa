#include "netem/reconfiguration.h"

#include <fmt/format.h>

namespace skein::netem {

ReconfigurationResult ApplyNetemChange(const config::NetemChange& change,
                                       NetworkSettings* settings) {
  if (const auto problem = config::ValidateNetemChange(change, settings->spec.num_agents)) {
    return {false, "", problem->Describe()};
  }
  NetworkSettings next = *settings;
  std::string what;
  const auto add = [&](const std::string& part) { what += (what.empty() ? "" : ", ") + part; };
  if (change.p) {
    next.spec.link.kind = core::LinkModelSpec::Kind::kBernoulli;
    next.spec.link.p = *change.p;
    add(fmt::format("p = {}", *change.p));
  }
  if (change.tau_max_steps) {
    const int tau = *change.tau_max_steps;
    next.tau_max_steps = tau;
    next.spec.delays.t_m_s = tau * next.spec.sigma_s;
    next.spec.delays.internal_default = {core::DelaySpec::Kind::kUniform, 0};
    next.spec.delays.internal_per_agent.clear();
    next.spec.delays.channel_default = {core::DelaySpec::Kind::kUniform, 0};
    next.spec.delays.channel_per_link.clear();
    add(fmt::format("delays uniform on {{0..{}}}", tau));
  }
  if (change.t_m_s) {
    next.drop_above_s = *change.t_m_s;
    add(fmt::format("drop above t_m = {} s", *change.t_m_s));
  }
  if (change.links) {
    next.spec.edges = *change.links;
    next.spec.delays.channel_per_link.clear();
    add(fmt::format("{} links", change.links->size()));
  }
  *settings = std::move(next);
  return {true, what, ""};
}

dds::NetemConfigReport RunningConfig(const NetworkSettings& s) {
  dds::NetemConfigReport r;
  if (s.spec.link.kind == core::LinkModelSpec::Kind::kBernoulli) r.p = s.spec.link.p;
  r.t_m_s = s.drop_above_s;
  r.tau_max_steps = s.tau_max_steps;
  r.links = s.spec.edges;
  return r;
}

}  // namespace skein::netem

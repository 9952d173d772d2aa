#include "skein/config/netem_change.h"

#include <climits>
#include <cmath>
#include <set>
#include <utility>

#include <fmt/format.h>

#include "yaml_reader.h"

namespace skein::config {

std::string NetemChangeProblem::Describe() const {
  return key + (link_index >= 0 ? fmt::format("[{}]", link_index) : "") + ": " + reason;
}

std::optional<NetemChangeProblem> ValidateNetemChange(const NetemChange& c, int num_agents) {
  const auto problem = [](std::string key, std::string reason, int link = -1) {
    return std::optional<NetemChangeProblem>(
        NetemChangeProblem{std::move(key), link, std::move(reason)});
  };
  if (!c.p && !c.t_m_s && !c.tau_max_steps && !c.links) {
    return problem("change", "no change given (set at least one of p, t_m, tau_max, links)");
  }
  if (c.p && !(*c.p >= 0.0 && *c.p <= 1.0)) {
    return problem("p", fmt::format("{} is not a probability in [0, 1]", *c.p));
  }
  if (c.t_m_s && !(std::isfinite(*c.t_m_s) && *c.t_m_s >= 0.0 && *c.t_m_s <= kMaxChangeTmS)) {
    return problem("t_m",
                   fmt::format("{} s is not a delay bound in [0, {}] s", *c.t_m_s, kMaxChangeTmS));
  }
  if (c.tau_max_steps && (*c.tau_max_steps < 0 || *c.tau_max_steps > kMaxChangeTauSteps)) {
    return problem("tau_max",
                   fmt::format("{} is outside [0, {}] steps (netem keeps {} steps of history)",
                               *c.tau_max_steps, kMaxChangeTauSteps, kMaxChangeTauSteps));
  }
  if (c.apply_at_step < 0) {
    return problem("apply_at_step", fmt::format("{} is negative", c.apply_at_step));
  }
  if (c.links) {
    if (c.links->empty()) {
      return problem("links", "an empty link list (to take every link down, set p: 0)");
    }
    std::set<std::pair<int, int>> seen;
    for (std::size_t k = 0; k < c.links->size(); ++k) {
      const core::Edge& e = (*c.links)[k];
      const int link = static_cast<int>(k);
      // Ids are 1-based in every message.
      for (const int end : {e.i, e.j}) {
        if (end < 0) return problem("links", fmt::format("agent id {} < 1", end + 1), link);
        if (num_agents > 0 && end >= num_agents) {
          return problem("links",
                         fmt::format("agent {} is not in the swarm of {}", end + 1, num_agents),
                         link);
        }
      }
      if (e.i == e.j) {
        return problem("links", fmt::format("a link cannot join agent {} to itself", e.i + 1),
                       link);
      }
      if (!seen.insert({std::min(e.i, e.j), std::max(e.i, e.j)}).second) {
        return problem("links", fmt::format("link [{}, {}] is given twice", e.i + 1, e.j + 1),
                       link);
      }
    }
  }
  return std::nullopt;
}

NetemChange ParseNetemChange(const std::string& yaml_text, const std::string& source_name) {
  using internal::Item;
  const internal::Reader in(source_name);
  const Item root = internal::RootItem(internal::ParseDocument(yaml_text, source_name));
  in.CheckKeys(root, {"p", "t_m", "tau_max", "links", "apply_at_step"});
  // Types here; every range in ValidateNetemChange, which the wire path uses too.
  NetemChange c;
  if (auto v = in.Find(root, "p")) c.p = in.Number(*v);
  if (auto v = in.Find(root, "t_m")) c.t_m_s = in.Number(*v);
  if (auto v = in.Find(root, "tau_max")) c.tau_max_steps = in.Int(*v, INT_MIN);
  if (auto v = in.Find(root, "apply_at_step")) c.apply_at_step = in.Integer(*v);
  std::vector<Item> link_items;
  if (auto v = in.Find(root, "links")) {
    std::vector<core::Edge> edges;
    link_items = in.Elements(*v, "a link [i, j]");
    for (const Item& e : link_items) {
      const auto ends = in.Elements(e, "an agent id");
      if (ends.size() != 2)
        in.Fail(e, "expected a link [i, j], found " + internal::Describe(e.node));
      // 1-based ids, kept in int range so that id - 1 cannot overflow.
      edges.push_back({in.Int(ends[0], INT_MIN + 1) - 1, in.Int(ends[1], INT_MIN + 1) - 1});
    }
    c.links = edges;
  }
  if (const auto problem = ValidateNetemChange(c, 0)) {
    std::optional<Item> at =
        problem->key == "change" ? std::optional<Item>(root) : in.Find(root, problem->key);
    if (problem->link_index >= 0) at = link_items[static_cast<std::size_t>(problem->link_index)];
    in.Fail(at ? *at : root, problem->reason);
  }
  return c;
}

NetemChange LoadNetemChange(const std::string& path) {
  return ParseNetemChange(internal::ReadFile(path, "netem change file"), path);
}

}  // namespace skein::config

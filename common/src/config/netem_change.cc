#include "skein/config/netem_change.h"

#include "yaml_reader.h"

namespace skein::config {

NetemChange ParseNetemChange(const std::string& yaml_text, const std::string& source_name) {
  using internal::Item;
  const internal::Reader in(source_name);
  const Item root = internal::RootItem(internal::ParseDocument(yaml_text, source_name));
  in.CheckKeys(root, {"p", "t_m", "tau_max", "links", "apply_at_step"});
  NetemChange c;
  if (auto v = in.Find(root, "p")) c.p = in.Probability(*v);
  if (auto v = in.Find(root, "t_m")) c.t_m_s = in.NonNegative(*v);
  if (auto v = in.Find(root, "tau_max")) c.tau_max_steps = in.Int(*v, 0, 1000);
  if (auto v = in.Find(root, "apply_at_step")) c.apply_at_step = in.IntegerIn(*v, 0, INT64_MAX);
  if (auto v = in.Find(root, "links")) {
    std::vector<core::Edge> edges;
    for (const Item& e : in.Elements(*v, "a link [i, j]")) {
      const auto ends = in.Elements(e, "an agent id");
      if (ends.size() != 2)
        in.Fail(e, "expected a link [i, j], found " + internal::Describe(e.node));
      const int a = in.Int(ends[0], 1), b = in.Int(ends[1], 1);
      if (a == b) in.Fail(e, "a link cannot join agent " + std::to_string(a) + " to itself");
      edges.push_back({a - 1, b - 1});
    }
    c.links = edges;
  }
  if (!c.p && !c.t_m_s && !c.tau_max_steps && !c.links) {
    in.Fail(root, "no change given (set at least one of p, t_m, tau_max, links)");
  }
  return c;
}

NetemChange LoadNetemChange(const std::string& path) {
  return ParseNetemChange(internal::ReadFile(path, "netem change file"), path);
}

}  // namespace skein::config

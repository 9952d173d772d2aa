#include "skein/config/load.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "skein/core/deployment_plan.h"
#include "skein/core/topology_generator.h"
#include "skein/core/vec3.h"
#include "yaml_reader.h"

namespace skein::config {
namespace {

std::string FormatMessage(const std::string& source, int line, int column,
                          const std::string& key_path, const std::string& reason) {
  std::string out = source;
  if (line > 0) {
    // Appended piece by piece: `":" + std::to_string(...)` trips GCC 12's -Wrestrict at -O3.
    out += ':';
    out += std::to_string(line);
    out += ':';
    out += std::to_string(column);
  }
  out += ": ";
  if (!key_path.empty()) out += key_path + ": ";
  out += reason;
  return out;
}

}  // namespace

ConfigError::ConfigError(std::string source, int line, int column, std::string key_path,
                         std::string reason)
    : std::runtime_error(FormatMessage(source, line, column, key_path, reason)),
      source_(std::move(source)),
      line_(line),
      column_(column),
      key_path_(std::move(key_path)),
      reason_(std::move(reason)) {}

namespace {

using core::Norm;
using core::Vec3;
using internal::Describe;
using internal::FormatDouble;
using internal::Item;
using internal::Join;
using internal::Names;

// The input limits (skein/core/swarm_spec.h, config/README.md "Limits"), named in messages.
const std::string kPositionLimit = "positions are limited to " +
                                   FormatDouble(core::kMaxCoordinateM) +
                                   " m per component, config/README.md";
const std::string kSpeedLimit =
    "velocities are limited to " + FormatDouble(core::kMaxSpeedMps) + " m/s, config/README.md";

/// Walks the YAML tree and fills a SwarmSpec; every failure throws ConfigError.
class Parser : private internal::Reader {
 public:
  explicit Parser(std::string source) : Reader(std::move(source)) {}

  core::SwarmSpec Parse(const YAML::Node& root) {
    const Item top = internal::RootItem(root);
    if (!root.IsMap()) {
      Fail(top, "the document must be a map of scenario keys, found " + Describe(root));
    }
    CheckKeys(top, {"name", "num_agents", "sigma", "gains", "edges", "topology", "link_model",
                    "delays", "formation", "deployment", "deployment_plan", "delay_compensated",
                    "initial", "seed", "steps", "divergence_threshold"});
    core::SwarmSpec spec;
    if (auto item = Find(top, "name")) spec.name = String(*item);
    {
      const Item item = Require(top, "num_agents");
      spec.num_agents = static_cast<int>(
          IntegerIn(item, 1, core::kMaxAgents, "the largest swarm skein supports"));
    }
    {
      const Item item = Require(top, "sigma");
      Positive(item);
      spec.sigma_s = NumberIn(item, core::kMinSigmaS, core::kMaxSigmaS,
                              "the time slot is limited to [" + FormatDouble(core::kMinSigmaS) +
                                  ", " + FormatDouble(core::kMaxSigmaS) + "] s");
    }
    if (auto item = Find(top, "gains")) ParseGains(*item, spec.gains);
    ParseGraph(top, spec);
    if (auto item = Find(top, "link_model")) ParseLinkModel(*item, spec.link);
    if (auto item = Find(top, "delays")) ParseDelays(*item, spec);
    if (auto item = Find(top, "formation")) ParseFormation(*item, spec.num_agents, spec.formation);
    if (auto item = Find(top, "deployment")) ParseDeployment(*item, spec);
    if (auto item = Find(top, "delay_compensated")) spec.delay_compensated = Bool(*item);
    if (auto item = Find(top, "initial")) ParseInitial(*item, spec.num_agents, spec.initial);
    if (auto item = Find(top, "seed")) spec.seed = Unsigned(*item);
    const std::optional<Item> steps = Find(top, "steps");
    if (steps) spec.steps = IntegerIn(*steps, 1, core::kMaxSteps, "the limit on steps");
    if (auto item = Find(top, "divergence_threshold")) {
      Positive(*item);
      spec.divergence_threshold_m =
          NumberIn(*item, 0.0, core::kMaxDivergenceThresholdM, kPositionLimit);
    }
    // Last: the plan may take its start positions from `initial`.
    if (auto item = Find(top, "deployment_plan")) ParseDeploymentPlan(*item, top, spec);
    // Without `steps` (the default 1000) the message still names the key, at the document.
    CheckOutputSize(steps ? *steps : Item{top.node, "steps", top.mark}, spec);
    return spec;
  }

 private:
  /// steps * OutputBytesPerStep within kMaxOutputBytes: the CSVs of skein-sim --out and the
  /// ground station's recording grow by about that much per step.
  void CheckOutputSize(const Item& where, const core::SwarmSpec& spec) const {
    if (spec.steps <= core::MaxSteps(spec)) return;
    const double bytes =
        static_cast<double>(spec.steps) * static_cast<double>(core::OutputBytesPerStep(spec));
    Fail(where, std::to_string(spec.steps) + " steps of " + std::to_string(spec.num_agents) +
                    " agents and " + std::to_string(spec.edges.size()) +
                    " links would write about " + FormatDouble(bytes / 1e9) + " GB of output (" +
                    std::to_string(core::kStateRowBytes) + " bytes per agent and step, " +
                    std::to_string(2 * core::kLinkRowBytes) + " per link and step); the cap is " +
                    std::to_string(core::kMaxOutputBytes >> 30) + " GiB, so at most " +
                    std::to_string(core::MaxSteps(spec)) + " steps for this swarm");
  }

  /// A position [x, y, z], each component within kMaxCoordinateM.
  Vec3 Position(const Item& item) const {
    return Bounded(item, core::kMaxCoordinateM, kPositionLimit);
  }
  /// A velocity [x, y, z], each component within kMaxSpeedMps.
  Vec3 Velocity(const Item& item) const { return Bounded(item, core::kMaxSpeedMps, kSpeedLimit); }

  Vec3 Bounded(const Item& item, double limit, const std::string& why) const {
    const std::vector<Item> xs = Elements(item, "3 numbers [x, y, z]");
    if (xs.size() != 3) {
      Fail(item, "expected 3 numbers [x, y, z], found " + std::to_string(xs.size()));
    }
    return {NumberIn(xs[0], -limit, limit, why), NumberIn(xs[1], -limit, limit, why),
            NumberIn(xs[2], -limit, limit, why)};
  }

  std::vector<Vec3> Positions(const Item& seq, int num_agents) const {
    std::vector<Vec3> out;
    for (const Item& item : PerAgent(seq, num_agents, "[x, y, z] vectors")) {
      out.push_back(Position(item));
    }
    return out;
  }

  std::vector<Vec3> Velocities(const Item& seq, int num_agents) const {
    std::vector<Vec3> out;
    for (const Item& item : PerAgent(seq, num_agents, "[x, y, z] vectors")) {
      out.push_back(Velocity(item));
    }
    return out;
  }

  /// As Elements, with exactly one item per agent.
  std::vector<Item> PerAgent(const Item& seq, int num_agents, const std::string& what) const {
    std::vector<Item> out = Elements(seq, what);
    if (out.size() != static_cast<std::size_t>(num_agents)) {
      Fail(seq, "expected " + std::to_string(num_agents) +
                    " entries (one per agent, num_agents = " + std::to_string(num_agents) +
                    "), found " + std::to_string(out.size()));
    }
    return out;
  }

  /// An agent id 1..N in the file, returned 0-based.
  int AgentId(const Item& item, int num_agents) const {
    const std::int64_t id = [&] {
      const std::string& text = PlainScalar(item, "an agent id");
      std::int64_t value = 0;
      if (internal::ParseWhole(text, value) != std::errc()) {
        Fail(item, "expected an agent id (an integer), found " + Describe(item.node));
      }
      return value;
    }();
    if (id < 1 || id > num_agents) {
      Fail(item, "agent " + item.node.Scalar() + " does not exist (agent ids are 1.." +
                     std::to_string(num_agents) + ")");
    }
    return static_cast<int>(id - 1);
  }

  Vec3 Vector3(const Item& item) const {
    const std::vector<Item> xs = Elements(item, "3 numbers [x, y, z]");
    if (xs.size() != 3) {
      Fail(item, "expected 3 numbers [x, y, z], found " + std::to_string(xs.size()));
    }
    return {Number(xs[0]), Number(xs[1]), Number(xs[2])};
  }

  // ---- Sections --------------------------------------------------------------------------------

  void ParseGains(const Item& map, core::Gains& gains) const {
    CheckKeys(map, {"k1", "k2"});
    const std::string why = "gains are limited to +-" + FormatDouble(core::kMaxAbsGain);
    if (auto item = Find(map, "k1"))
      gains.k1 = NumberIn(*item, -core::kMaxAbsGain, core::kMaxAbsGain, why);
    if (auto item = Find(map, "k2"))
      gains.k2 = NumberIn(*item, -core::kMaxAbsGain, core::kMaxAbsGain, why);
  }

  /// The base graph: exactly one of `edges` (listed) and `topology` (generated).
  void ParseGraph(const Item& top, core::SwarmSpec& spec) const {
    const std::optional<Item> edges = Find(top, "edges");
    const std::optional<Item> topology = Find(top, "topology");
    if (edges && topology) {
      Fail(*topology, "give either 'edges' or 'topology', not both");
    }
    if (edges) {
      ParseEdges(*edges, spec);
    } else if (topology) {
      spec.edges = GenerateTopology(*topology, spec.num_agents);
    } else {
      Fail(top.mark, "edges", "required key 'edges' (or 'topology') is missing");
    }
  }

  /// The edges of a `topology: {kind: ...}` generator (skein/core/topology_generator.h).
  std::vector<core::Edge> GenerateTopology(const Item& map, int num_agents) const {
    using K = core::TopologyGeneratorSpec::Kind;
    core::TopologyGeneratorSpec topology;
    const std::string kind = Kind(map, {"ring", "complete", "grid", "random_regular"}, nullptr);
    const std::string context = "for topology kind '" + kind + "'";
    if (kind == "ring" || kind == "complete") {
      topology.kind = kind == "ring" ? K::kRing : K::kComplete;
      CheckKeys(map, {"kind"}, context);
    } else if (kind == "grid") {
      topology.kind = K::kGrid;
      CheckKeys(map, {"kind", "rows", "cols", "wrap"}, context);
      topology.rows = Int(Require(map, "rows"), 1, core::kMaxAgents);
      topology.cols = Int(Require(map, "cols"), 1, core::kMaxAgents);
      if (auto item = Find(map, "wrap")) topology.wrap = Bool(*item);
    } else {
      topology.kind = K::kRandomRegular;
      CheckKeys(map, {"kind", "degree", "seed"}, context);
      topology.degree = Int(Require(map, "degree"), 1, core::kMaxRandomRegularDegree);
      if (auto item = Find(map, "seed")) topology.seed = Unsigned(*item);
    }
    // What is left spans keys: rows x cols against num_agents, an odd N for random_regular, a
    // complete graph too large, or no matching found. The generator's message names the kind.
    try {
      return core::GenerateEdges(num_agents, topology);
    } catch (const std::invalid_argument& e) {
      Fail(map, e.what());
    } catch (const std::runtime_error& e) {
      Fail(map, e.what());
    }
  }

  void ParseEdges(const Item& seq, core::SwarmSpec& spec) const {
    std::set<std::pair<int, int>> seen;
    for (const Item& item : Elements(seq, "edges [i, j]")) {
      const std::vector<Item> ends = Elements(item, "2 agent ids [i, j]");
      if (ends.size() != 2) {
        Fail(item, "an edge must be 2 agent ids [i, j], found " + std::to_string(ends.size()));
      }
      const int i = AgentId(ends[0], spec.num_agents);
      const int j = AgentId(ends[1], spec.num_agents);
      if (i == j) Fail(item, "self-loop: an edge must join two different agents");
      if (!seen.insert({std::min(i, j), std::max(i, j)}).second) {
        Fail(item, "duplicate edge between agents " + std::to_string(i + 1) + " and " +
                       std::to_string(j + 1) + " (edges are undirected)");
      }
      spec.edges.push_back(core::Edge{i, j});
    }
  }

  void ParseLinkModel(const Item& map, core::LinkModelSpec& link) const {
    const std::string kind = Kind(map, {"bernoulli", "gilbert_elliott"}, "bernoulli");
    if (kind == "bernoulli") {
      link.kind = core::LinkModelSpec::Kind::kBernoulli;
      CheckKeys(map, {"kind", "p"}, "for link_model kind 'bernoulli'");
      if (auto item = Find(map, "p")) link.p = Probability(*item);
    } else {
      link.kind = core::LinkModelSpec::Kind::kGilbertElliott;
      CheckKeys(map, {"kind", "p_good", "p_bad", "good_to_bad", "bad_to_good"},
                "for link_model kind 'gilbert_elliott'");
      if (auto item = Find(map, "p_good")) link.p_good = Probability(*item);
      if (auto item = Find(map, "p_bad")) link.p_bad = Probability(*item);
      if (auto item = Find(map, "good_to_bad")) link.good_to_bad = Probability(*item);
      if (auto item = Find(map, "bad_to_good")) link.bad_to_good = Probability(*item);
    }
  }

  /// A delay law in `map`, which may also hold the keys `extra` (checked by the caller).
  core::DelaySpec DelayLaw(const Item& map, int tau_m, const core::SwarmSpec& spec,
                           Names extra = {}) const {
    core::DelaySpec law;
    const std::string kind = Kind(map, {"uniform", "fixed"}, nullptr);
    extra.push_back("kind");
    if (kind == "uniform") {
      law.kind = core::DelaySpec::Kind::kUniform;
      CheckKeys(map, extra, "for delay kind 'uniform' (uniform on {0..tau_m})");
      return law;
    }
    law.kind = core::DelaySpec::Kind::kFixed;
    extra.push_back("steps");
    CheckKeys(map, extra, "for delay kind 'fixed'");
    const Item steps = Require(map, "steps");
    law.steps = Int(steps, 0);
    if (law.steps > tau_m) {
      Fail(steps, "fixed delay of " + std::to_string(law.steps) +
                      " steps exceeds tau_m = " + std::to_string(tau_m) +
                      " (ceil(t_m / sigma) with t_m = " + FormatDouble(spec.delays.t_m_s) +
                      " s, sigma = " + FormatDouble(spec.sigma_s) + " s)");
    }
    return law;
  }

  void ParseDelays(const Item& map, core::SwarmSpec& spec) const {
    CheckKeys(map, {"t_m", "internal", "channel"});
    if (auto item = Find(map, "t_m")) {
      spec.delays.t_m_s = NonNegative(*item);
      // Checked on the ratio, before any conversion to int: t_m = 1e300 once overflowed to 0.
      const double ratio = std::ceil(spec.delays.t_m_s / spec.sigma_s - 1e-9);
      if (ratio > core::kMaxTauMSteps) {
        Fail(*item, "tau_m = ceil(t_m / sigma) = " + FormatDouble(ratio) + " steps exceeds " +
                        std::to_string(core::kMaxTauMSteps) + ", the most netem keeps (t_m <= " +
                        FormatDouble(core::kMaxTauMSteps * spec.sigma_s) +
                        " s at sigma = " + FormatDouble(spec.sigma_s) + " s)");
      }
    }
    const int tau_m = spec.tau_m();
    if (auto internal = Find(map, "internal")) {
      CheckKeys(*internal, {"default", "per_agent"});
      if (auto item = Find(*internal, "default")) {
        spec.delays.internal_default = DelayLaw(*item, tau_m, spec);
      }
      if (auto per_agent = Find(*internal, "per_agent")) {
        ExpectMap(*per_agent);
        if (per_agent->node.size() > 0) {
          spec.delays.internal_per_agent.assign(static_cast<std::size_t>(spec.num_agents),
                                                std::nullopt);
        }
        for (const auto& entry : per_agent->node) {
          const YAML::Node id = entry.first;
          const YAML::Node value = entry.second;
          const std::string path =
              id.IsScalar() ? Join(per_agent->path, id.Scalar()) : per_agent->path;
          const int agent = AgentId(Item{id, path, id.Mark()}, spec.num_agents);
          auto& slot = spec.delays.internal_per_agent[static_cast<std::size_t>(agent)];
          if (slot) Fail(id.Mark(), path, "duplicate entry for agent " + id.Scalar());
          const YAML::Mark mark = value.IsNull() ? id.Mark() : value.Mark();
          slot = DelayLaw(Item{value, path, mark}, tau_m, spec);
        }
      }
    }
    if (auto channel = Find(map, "channel")) {
      CheckKeys(*channel, {"default", "per_link"});
      if (auto item = Find(*channel, "default")) {
        spec.delays.channel_default = DelayLaw(*item, tau_m, spec);
      }
      if (auto per_link = Find(*channel, "per_link")) {
        std::set<std::pair<int, int>> seen;
        for (const Item& entry : Elements(*per_link, "{from, to, kind[, steps]} maps")) {
          core::ChannelDelayOverride link;
          link.delay = DelayLaw(entry, tau_m, spec, {"from", "to"});
          const Item from = Require(entry, "from");
          const Item to = Require(entry, "to");
          link.from = AgentId(from, spec.num_agents);
          link.to = AgentId(to, spec.num_agents);
          if (link.from == link.to) Fail(to, "a channel must join two different agents");
          bool in_graph = false;
          for (const core::Edge& e : spec.edges) {
            in_graph = in_graph || (e.i == link.from && e.j == link.to) ||
                       (e.i == link.to && e.j == link.from);
          }
          const std::string name =
              std::to_string(link.from + 1) + " -> " + std::to_string(link.to + 1);
          if (!in_graph) {
            Fail(entry, "channel " + name + " is not a link of the base graph (edges)");
          }
          if (!seen.insert({link.from, link.to}).second) {
            Fail(entry, "duplicate override for channel " + name);
          }
          spec.delays.channel_per_link.push_back(link);
        }
      }
    }
  }

  void ParseFormation(const Item& map, int num_agents, core::FormationSpec& formation) const {
    using K = core::FormationSpec::Kind;
    const std::string kind =
        Kind(map, {"circle_printed", "circle_consistent", "line", "offsets"}, "circle_consistent");
    const std::string context = "for formation kind '" + kind + "'";
    if (kind == "circle_printed" || kind == "circle_consistent") {
      formation.kind = kind == "circle_printed" ? K::kCirclePrinted : K::kCircleConsistent;
      CheckKeys(map, {"kind", "radius", "period_steps"}, context);
      if (auto item = Find(map, "radius")) {
        Positive(*item);
        formation.radius_m = NumberIn(*item, 0.0, core::kMaxCoordinateM, kPositionLimit);
      }
      if (auto item = Find(map, "period_steps")) formation.period_steps = Int(*item, 2);
    } else if (kind == "line") {
      formation.kind = K::kLine;
      CheckKeys(map, {"kind", "spacing", "direction"}, context);
      if (auto item = Find(map, "spacing")) {
        formation.spacing_m = Positive(*item);
        const double length = (num_agents - 1) * formation.spacing_m;
        if (length > core::kMaxCoordinateM) {
          Fail(*item, "the line (num_agents - 1) * spacing is " + FormatDouble(length) +
                          " m long (" + kPositionLimit + ")");
        }
      }
      if (auto item = Find(map, "direction")) {
        const Vec3 d = Vector3(*item);
        const double norm = Norm(d);
        if (!(norm > 0.0)) Fail(*item, "the line direction must be non-zero");
        formation.direction = {d[0] / norm, d[1] / norm, d[2] / norm};
      }
    } else {
      formation.kind = K::kOffsets;
      CheckKeys(map, {"kind", "offsets"}, context);
      formation.offsets = Positions(Require(map, "offsets"), num_agents);
    }
  }

  void ParseDeployment(const Item& seq, core::SwarmSpec& spec) const {
    for (const Item& entry : PerAgent(seq, spec.num_agents, "{start, target, velocity} maps")) {
      CheckKeys(entry, {"start", "target", "velocity"});
      core::TrajectorySpec t;
      t.start = Position(Require(entry, "start"));
      t.target = Position(Require(entry, "target"));
      const Item velocity = Require(entry, "velocity");
      t.velocity = Velocity(velocity);
      const Vec3 d = {t.target[0] - t.start[0], t.target[1] - t.start[1], t.target[2] - t.start[2]};
      const double d_norm = Norm(d);
      const double v_norm = Norm(t.velocity);
      const double scale = std::max({1.0, Norm(t.start), Norm(t.target)});
      if (v_norm == 0.0) {
        if (d_norm > 1e-9 * scale) {
          Fail(velocity, "a zero velocity never reaches the target; it needs target == start");
        }
      } else if (d_norm <= 1e-9 * scale) {
        Fail(velocity, "target == start, so the velocity must be zero");
      } else {
        const Vec3& v = t.velocity;
        const Vec3 cross = {v[1] * d[2] - v[2] * d[1], v[2] * d[0] - v[0] * d[2],
                            v[0] * d[1] - v[1] * d[0]};
        const double dot = v[0] * d[0] + v[1] * d[1] + v[2] * d[2];
        if (Norm(cross) > 1e-3 * v_norm * d_norm || dot <= 0.0) {
          Fail(velocity,
               "the velocity must point from start towards target (parallel to "
               "target - start, relative tolerance 1e-3)");
        }
        // A crawl (1e-300 m/s) would make the arrival step overflow.
        if (d_norm / v_norm > core::kMaxDurationS) {
          Fail(velocity, "reaches the target after " + FormatDouble(d_norm / v_norm) +
                             " s; a deployment may take at most " +
                             FormatDouble(core::kMaxDurationS) + " s");
        }
      }
      spec.deployment.push_back(t);
    }
  }

  /// `deployment_plan:` (config/README.md): parsed into a core::DeploymentPlanSpec, planned by
  /// core::PlanDeployment, and written into spec.deployment and spec.formation.
  void ParseDeploymentPlan(const Item& map, const Item& top, core::SwarmSpec& spec) const {
    using Case = core::DeploymentPlanSpec::Case;
    for (const char* other : {"deployment", "formation"}) {
      if (auto item = Find(top, other)) {
        Fail(*item, std::string("give either '") + other +
                        "' or 'deployment_plan', not both (the plan sets the trajectories and "
                        "the formation)");
      }
    }
    ExpectMap(map);
    core::DeploymentPlanSpec plan;
    const Item kase = Require(map, "case");
    plan.kind = Enum<Case>(
        kase, {{"independent", Case::kIndependent}, {"sub_formations", Case::kSubFormations}},
        "case");
    const int n = spec.num_agents;
    if (plan.kind == Case::kIndependent) {
      CheckKeys(map, {"case", "starts", "targets", "assign", "speed", "duration", "profile"},
                "for case 'independent'");
    } else {
      CheckKeys(map, {"case", "starts", "groups", "speed", "duration", "profile"},
                "for case 'sub_formations'");
    }
    const std::optional<Item> starts = Find(map, "starts");
    if (starts) {
      plan.starts = Positions(*starts, n);
    } else if (spec.initial.kind == core::InitialStateSpec::Kind::kExplicit) {
      plan.starts = spec.initial.positions;
    }
    if (auto item = Find(map, "profile")) ParseMotionProfile(*item, plan.profile);
    const std::optional<Item> speed = Find(map, "speed");
    const std::optional<Item> duration = Find(map, "duration");
    if (speed && duration) Fail(*duration, "give either 'speed' or 'duration', not both");
    if (speed) {
      Positive(*speed);
      plan.speed_mps = NumberIn(*speed, 0.0, core::kMaxSpeedMps, kSpeedLimit);
      if (plan.profile.kind != core::MotionProfileKind::kConstantVelocity) {
        Fail(*speed,
             "'speed' applies to profile kind 'constant_velocity' only; a smooth profile takes "
             "a 'duration' or its limits v_max and a_max");
      }
    }
    if (duration) {
      Positive(*duration);
      plan.duration_s =
          NumberIn(*duration, 0.0, core::kMaxDurationS, "the limit on a deployment's duration");
    }

    if (plan.kind == Case::kIndependent) {
      plan.targets = Positions(Require(map, "targets"), n);
      const std::optional<Item> assign = Find(map, "assign");
      if (assign) plan.assign = Bool(*assign);
      if (plan.assign && plan.starts.empty()) {
        Fail(assign ? *assign : map,
             "assigning targets needs the UAVs' start positions: give deployment_plan.starts, or "
             "initial: {kind: explicit, positions: ...}, or 'assign: false' for targets in id "
             "order");
      }
    } else {
      ParseGroups(Require(map, "groups"), n, plan);
    }

    // What is left spans keys (a duration too short for the limits, a missing timing); the
    // planner's message names the UAV or group.
    core::DeploymentPlan result;
    try {
      result = core::PlanDeployment(plan, n, spec.sigma_s);
    } catch (const std::invalid_argument& e) {
      const Item& where = speed ? *speed : duration ? *duration : map;
      Fail(where, e.what());
    }
    core::ApplyDeploymentPlan(result, &spec);
    spec.deployment_plan = std::move(plan);
  }

  void ParseMotionProfile(const Item& map, core::MotionProfileSpec& profile) const {
    using K = core::MotionProfileKind;
    const std::string kind =
        Kind(map, {"constant_velocity", "min_jerk", "trapezoid"}, "constant_velocity");
    const std::string context = "for profile kind '" + kind + "'";
    if (kind == "constant_velocity") {
      profile.kind = K::kConstantVelocity;
      // A constant velocity starts with a velocity step: no acceleration limit can hold.
      CheckKeys(map, {"kind", "v_max"},
                context +
                    "; it starts with a velocity step, so a_max cannot hold: use min_jerk "
                    "or trapezoid");
    } else {
      profile.kind = kind == "min_jerk" ? K::kMinJerk : K::kTrapezoid;
      CheckKeys(map, {"kind", "v_max", "a_max"}, context);
    }
    if (auto item = Find(map, "v_max")) {
      Positive(*item);
      profile.v_max_mps = NumberIn(*item, 0.0, core::kMaxSpeedMps, kSpeedLimit);
    }
    if (auto item = Find(map, "a_max")) {
      Positive(*item);
      profile.a_max_mps2 =
          NumberIn(*item, 0.0, core::kMaxAccelMps2,
                   "accelerations are limited to " + FormatDouble(core::kMaxAccelMps2) + " m/s^2");
    }
    if (profile.kind == K::kTrapezoid && !(profile.a_max_mps2 > 0.0)) {
      Fail(map.mark, Join(map.path, "a_max"), "required key 'a_max' is missing (" + context + ")");
    }
  }

  void ParseGroups(const Item& seq, int num_agents, core::DeploymentPlanSpec& plan) const {
    std::vector<std::string> group_of(static_cast<std::size_t>(num_agents));
    for (const Item& entry : Elements(seq, "{uavs, area[, offsets, start]} maps")) {
      CheckKeys(entry, {"uavs", "area", "offsets", "start"});
      core::DeploymentGroup group;
      const Item uavs = Require(entry, "uavs");
      const std::vector<Item> ids = Elements(uavs, "agent ids");
      if (ids.empty()) Fail(uavs, "a group needs at least one UAV");
      for (const Item& id : ids) {
        const int a = AgentId(id, num_agents);
        std::string& slot = group_of[static_cast<std::size_t>(a)];
        if (!slot.empty()) {
          Fail(id, "UAV " + std::to_string(a + 1) + " is already in " + slot +
                       " (a UAV belongs to exactly one group)");
        }
        slot = entry.path;
        group.agents.push_back(a);
      }
      group.area = Position(Require(entry, "area"));
      if (auto offsets = Find(entry, "offsets")) {
        const std::vector<Item> items = Elements(*offsets, "[x, y, z] vectors");
        if (items.size() != ids.size()) {
          Fail(*offsets, "expected " + std::to_string(ids.size()) + " offsets (one per UAV in " +
                             "uavs), found " + std::to_string(items.size()));
        }
        for (const Item& item : items) group.offsets.push_back(Position(item));
      } else {
        group.offsets.assign(ids.size(), Vec3{0, 0, 0});
      }
      if (auto start = Find(entry, "start")) group.start = Position(*start);
      plan.groups.push_back(std::move(group));
    }
    for (std::size_t i = 0; i < group_of.size(); ++i) {
      if (group_of[i].empty()) {
        Fail(seq, "UAV " + std::to_string(i + 1) +
                      " is in no group (every UAV belongs to exactly one; a UAV that flies alone "
                      "is a group of one)");
      }
    }
  }

  void ParseInitial(const Item& map, int num_agents, core::InitialStateSpec& initial) const {
    const std::string kind = Kind(map, {"random", "explicit"}, "random");
    if (kind == "random") {
      initial.kind = core::InitialStateSpec::Kind::kRandom;
      CheckKeys(map, {"kind", "position_range", "velocity_range"}, "for initial kind 'random'");
      if (auto item = Find(map, "position_range")) {
        initial.position_range_m = NumberIn(*item, 0.0, core::kMaxCoordinateM, kPositionLimit);
      }
      if (auto item = Find(map, "velocity_range")) {
        initial.velocity_range_mps = NumberIn(*item, 0.0, core::kMaxSpeedMps, kSpeedLimit);
      }
    } else {
      initial.kind = core::InitialStateSpec::Kind::kExplicit;
      CheckKeys(map, {"kind", "positions", "velocities"}, "for initial kind 'explicit'");
      initial.positions = Positions(Require(map, "positions"), num_agents);
      if (auto item = Find(map, "velocities")) initial.velocities = Velocities(*item, num_agents);
    }
  }
};

}  // namespace

core::SwarmSpec ParseSwarmSpec(const std::string& yaml_text, const std::string& source_name) {
  return Parser(source_name).Parse(internal::ParseDocument(yaml_text, source_name));
}

void OverrideSteps(std::int64_t steps, const std::string& option, core::SwarmSpec* spec) {
  const std::int64_t most = std::min(core::kMaxSteps, core::MaxSteps(*spec));
  if (steps < 1 || steps > most) {
    throw ConfigError(option, 0, 0, "steps",
                      std::to_string(steps) + " is outside 1.." + std::to_string(most) +
                          " (the limit on steps and on the output of " +
                          std::to_string(spec->num_agents) + " agents, " +
                          std::to_string(core::kMaxOutputBytes >> 30) + " GiB)");
  }
  spec->steps = steps;
}

core::SwarmSpec LoadSwarmSpec(const std::string& path) {
  return ParseSwarmSpec(internal::ReadFile(path, "scenario file"), path);
}

}  // namespace skein::config

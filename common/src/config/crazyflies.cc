#include "skein/config/crazyflies.h"

#include <algorithm>
#include <map>
#include <string>

#include <yaml-cpp/yaml.h>

#include "skein/config/load.h"
#include "yaml_reader.h"

namespace skein::config {
namespace {

using internal::Item;

class FleetParser : private internal::Reader {
 public:
  explicit FleetParser(std::string source) : Reader(std::move(source)) {}

  Fleet Parse(const YAML::Node& root) const {
    const Item top = internal::RootItem(root);
    if (!root.IsMap()) Fail(top, "the document must be a map with 'robots:'");
    CheckKeys(top, {"fileversion", "robots", "robot_types", "all", "skein"});
    Fleet fleet;
    if (auto item = Find(top, "skein")) fleet.uplink = Uplink(*item);
    const Item robots = Require(top, "robots");
    ExpectMap(robots);
    std::map<int, std::string> by_agent;  // agent id -> robot name, for duplicate errors
    std::map<std::string, std::string> by_uri;
    int order = 0;
    std::map<std::string, int> names;
    for (auto it = robots.node.begin(); it != robots.node.end(); ++it) {
      if (!it->first.IsScalar()) Fail(robots, "a robot's name must be a plain string");
      const std::string name = it->first.Scalar();
      const Item robot{it->second, internal::Join(robots.path, name), it->first.Mark()};
      if (++names[name] > 1) Fail(robot, "robot '" + name + "' is listed twice");
      ExpectMap(robot);
      CheckKeys(robot, {"enabled", "uri", "initial_position", "type", "skein_agent",
                        "firmware_params", "firmware_logging", "reference_frame"});
      const auto enabled = Find(robot, "enabled");
      if (enabled && !Bool(*enabled)) continue;
      ++order;
      CrazyflieRobot r;
      r.name = name;
      const Item uri = Require(robot, "uri");
      r.uri = String(uri);
      if (r.uri.empty()) Fail(uri, "the uri is empty");
      if (auto pos = Find(robot, "initial_position")) r.initial_position_m = Vec3(*pos);
      if (auto id = Find(robot, "skein_agent")) {
        r.agent_id = Int(*id, 1);
      } else {
        r.agent_id = order;
      }
      if (auto [at, fresh] = by_agent.emplace(r.agent_id, name); !fresh) {
        Fail(robot, "robots '" + at->second + "' and '" + name + "' both fly agent " +
                        std::to_string(r.agent_id));
      }
      if (auto [at, fresh] = by_uri.emplace(r.uri, name); !fresh) {
        Fail(uri, "robots '" + at->second + "' and '" + name + "' share the uri " + r.uri);
      }
      fleet.robots.push_back(r);
    }
    if (fleet.robots.empty()) Fail(robots, "no enabled robot");
    std::sort(fleet.robots.begin(), fleet.robots.end(),
              [](const auto& a, const auto& b) { return a.agent_id < b.agent_id; });
    return fleet;
  }

 private:
  Vec3m Vec3(const Item& item) const {
    const auto elements = Elements(item, "a coordinate");
    if (elements.size() != 3) {
      Fail(item, "expected 3 numbers [x, y, z], found " + std::to_string(elements.size()));
    }
    return {Number(elements[0]), Number(elements[1]), Number(elements[2])};
  }

  UplinkSettings Uplink(const Item& item) const {
    CheckKeys(item, {"scale", "offset", "rate_hz", "geofence", "v_max", "a_max", "min_separation",
                     "tracking_bound", "takeoff_height", "takeoff_duration", "land_duration",
                     "link_timeout"});
    UplinkSettings s;
    if (auto v = Find(item, "scale")) s.scale = Positive(*v);
    if (auto v = Find(item, "offset")) s.offset_m = Vec3(*v);
    if (auto v = Find(item, "rate_hz")) {
      s.rate_hz = Positive(*v);
      if (s.rate_hz > kMaxRateHz) {
        Fail(*v, "must be <= " + internal::FormatDouble(kMaxRateHz) + " Hz, got " +
                     internal::FormatDouble(s.rate_hz));
      }
    }
    if (auto v = Find(item, "geofence")) {
      CheckKeys(*v, {"min", "max"});
      s.geofence.min_m = Vec3(Require(*v, "min"));
      s.geofence.max_m = Vec3(Require(*v, "max"));
      for (int k = 0; k < 3; ++k) {
        if (s.geofence.min_m[k] >= s.geofence.max_m[k]) {
          Fail(*v, "min must be below max on every axis (axis " + std::string(1, "xyz"[k]) + ")");
        }
      }
    }
    if (auto v = Find(item, "v_max")) s.v_max_mps = Positive(*v);
    if (auto v = Find(item, "a_max")) s.a_max_mps2 = Positive(*v);
    if (auto v = Find(item, "min_separation")) s.min_separation_m = NonNegative(*v);
    if (auto v = Find(item, "tracking_bound")) s.tracking_bound_m = Positive(*v);
    if (auto v = Find(item, "takeoff_height")) s.takeoff_height_m = Positive(*v);
    if (auto v = Find(item, "takeoff_duration")) s.takeoff_duration_s = Positive(*v);
    if (auto v = Find(item, "land_duration")) s.land_duration_s = Positive(*v);
    if (auto v = Find(item, "link_timeout")) s.link_timeout_s = Positive(*v);
    return s;
  }

  // A radio carries at most ~1000 packets/s; beyond this the setpoints would only queue.
  static constexpr double kMaxRateHz = 500.0;
};

}  // namespace

Fleet ParseFleet(const std::string& yaml_text, const std::string& source_name) {
  return FleetParser(source_name).Parse(internal::ParseDocument(yaml_text, source_name));
}

Fleet LoadFleet(const std::string& path) {
  return ParseFleet(internal::ReadFile(path, "fleet file"), path);
}

}  // namespace skein::config

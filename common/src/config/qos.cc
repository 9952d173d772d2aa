#include "skein/config/qos.h"

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <system_error>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "skein/config/load.h"
#include "yaml_reader.h"

namespace skein::config {
namespace {

using internal::Describe;
using internal::FormatDouble;
using internal::IsDottedQuad;
using internal::Item;

/// Walks the YAML tree of a QoS file and fills DdsSettings; every failure throws ConfigError.
class QosParser : private internal::Reader {
 public:
  /// `base_dir` is where a relative profiles_file is looked up ("" = the working directory).
  QosParser(std::string source, std::filesystem::path base_dir)
      : Reader(std::move(source)), base_dir_(std::move(base_dir)) {}

  DdsSettings Parse(const YAML::Node& root) const {
    DdsSettings s;
    if (root.IsNull()) return s;  // every key is optional, so an empty file means all defaults
    const Item top = internal::RootItem(root);
    if (!root.IsMap()) {
      Fail(top, "the document must be a map of DDS settings, found " + Describe(root));
    }
    CheckKeys(top, {"domain_id", "transport", "discovery", "lease_duration", "deadline_factor",
                    "lifespan", "profiles_file", "security", "topics"});
    if (auto item = Find(top, "domain_id")) {
      s.domain_id = IntIn(*item, 0, kMaxDomainId, "a DDS domain id");
    }
    if (auto item = Find(top, "transport")) {
      using T = DdsSettings::Transport;
      s.transport =
          Enum<T>(*item, {{"shm", T::kShm}, {"udp", T::kUdp}, {"both", T::kBoth}, {"xml", T::kXml}},
                  "transport");
    }
    if (auto item = Find(top, "discovery")) ParseDiscovery(*item, s);
    if (auto item = Find(top, "lease_duration")) s.lease_duration_s = Positive(*item);
    if (auto item = Find(top, "deadline_factor")) s.deadline_factor = Positive(*item);
    if (auto item = Find(top, "lifespan")) s.lifespan_s = Lifespan(*item);
    if (auto item = Find(top, "profiles_file")) s.profiles_file = ProfilesFile(*item);
    if (auto item = Find(top, "topics")) ParseTopics(*item, s);
    if (auto item = Find(top, "security")) ParseSecurity(*item, s.security);
    return s;
  }

 private:
  /// An integer in [lo, hi]; `what` names it in the range error.
  int IntIn(const Item& item, std::int64_t lo, std::int64_t hi, const std::string& what) const {
    const std::int64_t value = Integer(item);
    if (value < lo || value > hi) {
      Fail(item, what + " must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " +
                     item.node.Scalar());
    }
    return static_cast<int>(value);
  }

  void ParseDiscovery(const Item& map, DdsSettings& s) const {
    CheckKeys(map, {"mode", "server", "port", "server_id"});
    if (auto item = Find(map, "mode")) {
      using D = DdsSettings::Discovery;
      s.discovery =
          Enum<D>(*item, {{"simple", D::kSimple}, {"server", D::kServer}}, "discovery mode");
    }
    if (auto item = Find(map, "server")) {
      const std::string address = String(*item);
      if (!IsDottedQuad(address)) {
        Fail(*item,
             "expected an IPv4 address a.b.c.d (four numbers 0..255, no leading zeros), "
             "found " +
                 Describe(item->node));
      }
      s.server_address = address;
    }
    if (auto item = Find(map, "port")) s.server_port = IntIn(*item, 1, 65535, "a UDP port");
    if (auto item = Find(map, "server_id")) {
      s.server_id = IntIn(*item, 0, 255, "a discovery server id (fast-discovery-server -i)");
    }
  }

  /// `t_m` (=> -1: the swarm's delay bound) or seconds > 0.
  double Lifespan(const Item& item) const {
    if (internal::IsPlainScalar(item.node) && item.node.Scalar() == "t_m") return -1.0;
    const double value = Number(item, "t_m or a number of seconds > 0");
    if (!(value > 0.0)) {
      Fail(item,
           "must be > 0 seconds, or t_m for the swarm's delay bound, got " + FormatDouble(value));
    }
    return value;
  }

  /// "" or the path of an existing file, resolved against base_dir_ if relative.
  std::string ProfilesFile(const Item& item) const {
    std::string text = String(item);
    if (text.empty()) return text;
    std::filesystem::path path(text);
    if (path.is_relative() && !base_dir_.empty()) path = base_dir_ / path;
    std::string resolved = path.string();
    const std::string shown = "'" + text + "'" + (resolved == text ? "" : " (" + resolved + ")");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      Fail(item, "the Fast DDS XML profiles file " + shown + " does not exist");
    }
    if (std::filesystem::is_directory(path, ec)) {
      Fail(item, "the Fast DDS XML profiles file " + shown + " is a directory");
    }
    return resolved;
  }

  /// `security: on|off` (true|false), or a map {enabled, pki_dir}.
  void ParseSecurity(const Item& item, SecuritySettings& sec) const {
    if (!item.node.IsMap()) {
      if (!item.node.IsScalar()) {
        Fail(item, "expected on, off or a map {enabled, pki_dir}, found " + Describe(item.node));
      }
      sec.enabled = Bool(item);
      return;
    }
    CheckKeys(item, {"enabled", "pki_dir"});
    if (auto enabled = Find(item, "enabled")) sec.enabled = Bool(*enabled);
    if (auto dir = Find(item, "pki_dir")) sec.pki_dir = PkiDir(*dir);
  }

  /// "" (the default PKI location) or a directory, resolved against base_dir_ if relative. It
  /// need not exist yet (skein-pki creates it), but must not be a file.
  std::string PkiDir(const Item& item) const {
    std::string text = String(item);
    if (text.empty()) return text;
    std::filesystem::path path(text);
    if (path.is_relative() && !base_dir_.empty()) path = base_dir_ / path;
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_directory(path, ec)) {
      Fail(item, "the PKI directory '" + path.string() + "' is a file, not a directory");
    }
    return path.string();
  }

  void ParseTopics(const Item& map, DdsSettings& s) const {
    CheckKeys(map, {"state", "link_sample", "link_status", "mission", "clock", "netem_config"});
    if (auto item = Find(map, "state")) ParseTopic(*item, s.state);
    if (auto item = Find(map, "link_sample")) ParseTopic(*item, s.link_sample);
    if (auto item = Find(map, "link_status")) ParseTopic(*item, s.link_status);
    if (auto item = Find(map, "mission")) {
      ParseTopic(*item, s.mission);
      CheckMission(*item, s.mission);
    }
    if (auto item = Find(map, "clock")) ParseTopic(*item, s.clock);
    if (auto item = Find(map, "netem_config")) ParseTopic(*item, s.netem_config);
  }

  void ParseTopic(const Item& map, TopicQos& q) const {
    using R = TopicQos::Reliability;
    using D = TopicQos::Durability;
    CheckKeys(map, {"reliability", "durability", "history"});
    if (auto item = Find(map, "reliability")) {
      q.reliability = Enum<R>(*item, {{"best_effort", R::kBestEffort}, {"reliable", R::kReliable}},
                              "reliability");
    }
    if (auto item = Find(map, "durability")) {
      q.durability =
          Enum<D>(*item, {{"volatile", D::kVolatile}, {"transient_local", D::kTransientLocal}},
                  "durability");
    }
    if (auto item = Find(map, "history")) {
      if (internal::IsPlainScalar(item->node) && item->node.Scalar() == "keep_all") {
        q.keep_all = true;
      } else {
        const std::int64_t depth = Integer(*item, "keep_all or an integer depth >= 1");
        if (depth < 1) {
          Fail(*item,
               "a KEEP_LAST history depth must be >= 1 (or keep_all), got " + item->node.Scalar());
        }
        if (depth > std::numeric_limits<std::int32_t>::max()) {
          Fail(*item, "a KEEP_LAST history depth must be <= " +
                          std::to_string(std::numeric_limits<std::int32_t>::max()) + ", got " +
                          item->node.Scalar());
        }
        q.keep_all = false;
        q.history_depth = static_cast<int>(depth);
      }
    }
  }

  /// An agent that starts after the ground station published the mission must still get it, so
  /// the mission topic must be reliable and transient-local.
  void CheckMission(const Item& map, const TopicQos& q) const {
    // The item of `key`, or the map itself (with the key's path) if the key was left out.
    const auto at = [&](const std::string& key) {
      if (auto item = Find(map, key)) return *item;
      return Item{map.node, internal::Join(map.path, key), map.mark};
    };
    if (q.reliability != TopicQos::Reliability::kReliable) {
      Fail(at("reliability"),
           "the mission topic must be reliable, not best_effort: a best-effort mission sample can "
           "be lost, and agents (including late joiners) must get the mission");
    }
    if (q.durability != TopicQos::Durability::kTransientLocal) {
      Fail(at("durability"),
           "the mission topic must be transient_local, not volatile: agents that join late must "
           "still get the mission published before they started");
    }
  }

  std::filesystem::path base_dir_;
};

DdsSettings Parse(const std::string& yaml_text, const std::string& source_name,
                  const std::filesystem::path& base_dir) {
  return QosParser(source_name, base_dir).Parse(internal::ParseDocument(yaml_text, source_name));
}

}  // namespace

std::string DefaultPkiDir() {
  const auto env = [](const char* name) {
    const char* value = std::getenv(name);
    return std::string(value != nullptr ? value : "");
  };
  if (std::string dir = env("SKEIN_PKI_DIR"); !dir.empty()) return dir;
  if (std::string data = env("XDG_DATA_HOME"); !data.empty()) return data + "/skein/pki";
  const std::string home = env("HOME");
  return (home.empty() ? std::string(".") : home) + "/.local/share/skein/pki";
}

DdsSettings ParseDdsSettings(const std::string& yaml_text, const std::string& source_name) {
  return Parse(yaml_text, source_name, {});
}

DdsSettings LoadDdsSettings(const std::string& path) {
  const std::string text = internal::ReadFile(path, "QoS file");
  return Parse(text, path, std::filesystem::path(path).parent_path());
}

}  // namespace skein::config

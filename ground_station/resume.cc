#include "ground_station/resume.h"

#include <fmt/format.h>

#include <map>

namespace skein::ground {
namespace {

std::int64_t ParseInt(const std::map<std::string, std::string>& meta, const char* key,
                      const std::string& path) {
  const auto it = meta.find(key);
  if (it == meta.end()) {
    throw ResumeRefused("recording '" + path + "' has no " + key +
                        ": no mission was published into it; remove it and start afresh");
  }
  try {
    std::size_t end = 0;
    const long long v = std::stoll(it->second, &end);
    if (end != it->second.size()) throw std::invalid_argument(key);
    return v;
  } catch (const std::exception&) {
    throw ResumeRefused("recording '" + path + "': " + key + " is '" + it->second +
                        "', not an integer");
  }
}

}  // namespace

ResumePoint CheckResumable(const Recorder& rec, const ResumeRequest& q) {
  const std::string& path = rec.path();
  const std::map<std::string, std::string> meta = rec.ReadMeta();
  const auto get = [&](const char* key) {
    const auto it = meta.find(key);
    return it == meta.end() ? std::string() : it->second;
  };
  if (get(meta_key::kScenarioYaml) != q.scenario_yaml) {
    throw ResumeRefused("recording '" + path + "' is of another scenario (" +
                        get(meta_key::kConfigPath) + "); resume it with the same scenario file");
  }
  if (get(meta_key::kMode) != cli::ModeName(q.mode)) {
    throw ResumeRefused("recording '" + path + "' is a " + get(meta_key::kMode) + " run, not " +
                        std::string(cli::ModeName(q.mode)));
  }
  ResumePoint p;
  p.revision = static_cast<std::uint32_t>(ParseInt(meta, meta_key::kMissionRevision, path));
  p.start_time_ns = ParseInt(meta, meta_key::kMissionStartTimeNs, path);
  p.steps = ParseInt(meta, meta_key::kSteps, path);
  std::string ended;
  rec.ForEachEvent([&](const StoredEvent& e) {
    if (e.kind == "start" || e.kind == "resume") ++p.runs;
    if (e.kind == "finished") ended = e.kind;
  });
  if (!ended.empty()) {
    throw ResumeRefused("the mission in recording '" + path +
                        "' is finished; nothing to resume (record a new run into another file)");
  }
  rec.ForEachState([&](const StoredState& s) {
    if (s.state && s.step > p.last_step) p.last_step = s.step;
    if (s.received_ns > p.last_received_ns) p.last_received_ns = s.received_ns;
  });
  if (q.mode == cli::RunMode::kRealtime) {
    // Past the last step and the agents' linger, no agent is flying the mission any more.
    const auto period = static_cast<std::int64_t>(q.sigma_s * 1e9);
    const std::int64_t end_ns = p.start_time_ns + (p.steps + q.tau_m + 2) * period;
    if (q.now_realtime_ns > end_ns) {
      throw ResumeRefused(fmt::format(
          "the realtime mission in recording '{}' ended {:.1f} s ago; nothing to resume", path,
          static_cast<double>(q.now_realtime_ns - end_ns) / 1e9));
    }
  }
  return p;
}

std::string DescribeGap(const ResumePoint& p, std::int64_t now_realtime_ns) {
  if (p.last_received_ns == 0) {
    return fmt::format("no state recorded before the restart at t_ns {}", now_realtime_ns);
  }
  return fmt::format(
      "no recording from t_ns {} (last state: step {}) to t_ns {} ({:.1f} s): the ground station "
      "was down",
      p.last_received_ns, p.last_step, now_realtime_ns,
      static_cast<double>(now_realtime_ns - p.last_received_ns) / 1e9);
}

}  // namespace skein::ground

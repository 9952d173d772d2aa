#include "ground_station/export.h"

#include <sqlite3.h>

#include <array>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include "ground_station/recorder.h"
#include "skein/cli/run_output.h"
#include "skein/config/load.h"
#include "skein/core/reference.h"

namespace skein::ground {
namespace {

// Writes one step's recorded links in the scenario's edge order, then any others by (i, j).
std::int64_t WriteLinkStep(const std::vector<core::Edge>& edges,
                           std::map<std::pair<int, int>, StoredLink>* rows,
                           cli::LinksCsvWriter* out) {
  std::int64_t written = 0;
  auto write = [&](const StoredLink& l, int i, int j, bool swapped) {
    cli::LinkRow row;
    row.step = l.step;
    row.i = i;
    row.j = j;
    row.alive = l.alive;
    row.delay_ij = swapped ? l.delay_ji : l.delay_ij;
    row.delay_ji = swapped ? l.delay_ij : l.delay_ji;
    out->WriteRow(row);
    ++written;
  };
  for (const core::Edge& e : edges) {
    const int i = e.i + 1, j = e.j + 1;
    if (auto it = rows->find({i, j}); it != rows->end()) {
      write(it->second, i, j, false);
      rows->erase(it);
    } else if (it = rows->find({j, i}); it != rows->end()) {
      write(it->second, i, j, true);
      rows->erase(it);
    }
  }
  for (const auto& [ij, l] : *rows) write(l, ij.first, ij.second, false);
  rows->clear();
  return written;
}

}  // namespace

ExportResult ExportRecording(const std::string& db_path, const std::string& out_dir) {
  const Recorder rec(db_path, Recorder::OpenMode::kReadOnly);
  const std::map<std::string, std::string> meta = rec.ReadMeta();
  const auto yaml = meta.find(meta_key::kScenarioYaml);
  if (yaml == meta.end()) {
    throw std::runtime_error("recording '" + db_path + "' has no '" + meta_key::kScenarioYaml +
                             "' in its meta table");
  }
  const auto source = meta.find(meta_key::kConfigPath);
  core::SwarmSpec spec = config::ParseSwarmSpec(
      yaml->second, source != meta.end() ? source->second : db_path + ":meta");
  // The run's step count, which the ground station's --steps may have set.
  if (const auto steps = meta.find(meta_key::kSteps); steps != meta.end()) {
    const std::string& text = steps->second;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), spec.steps);
    if (ec != std::errc() || end != text.data() + text.size() || spec.steps < 1) {
      throw std::runtime_error("recording '" + db_path + "': meta '" + meta_key::kSteps +
                               "' is not a step count: '" + text + "'");
    }
  }
  const core::ReferenceModel reference(spec);

  std::filesystem::create_directories(out_dir);
  ExportResult result;
  result.states_path = (std::filesystem::path(out_dir) / "states.csv").string();
  result.links_path = (std::filesystem::path(out_dir) / "links.csv").string();

  cli::StatesCsvWriter states(result.states_path, spec.sigma_s);
  rec.ForEachState([&](const StoredState& s) {
    if (!s.state || s.step < 0 || s.step >= spec.steps) return;
    if (s.agent_id < 1 || s.agent_id > spec.num_agents) return;
    cli::StateRow row;
    row.step = s.step;
    row.agent_id = s.agent_id;
    row.state = *s.state;
    row.ref = reference.At(s.agent_id - 1, s.step);
    row.input = s.input;
    row.internal_delay = s.internal_delay;
    states.WriteRow(row);
    ++result.state_rows;
  });

  cli::LinksCsvWriter links(result.links_path);
  std::map<std::pair<int, int>, StoredLink> step_rows;
  std::int64_t current = -1;
  rec.ForEachLink([&](const StoredLink& l) {
    if (l.step < 0 || l.step >= spec.steps) return;
    if (l.step != current) {
      result.link_rows += WriteLinkStep(spec.edges, &step_rows, &links);
      current = l.step;
    }
    step_rows[{l.i, l.j}] = l;
  });
  result.link_rows += WriteLinkStep(spec.edges, &step_rows, &links);
  return result;
}

}  // namespace skein::ground

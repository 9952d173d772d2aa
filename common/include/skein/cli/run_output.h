#pragma once
/// @file
/// The files and JSON a run produces: the per-step state CSV, the link-state CSV and the summary
/// JSON, shared by skein-sim and the ground station's export (skein_ground export).

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "skein/core/sample_check.h"
#include "skein/core/simulator.h"
#include "skein/core/summary.h"

namespace skein::cli {

/// One row of states.csv: agent `agent_id` at step t with xi(t), r(t) and u(t), tau_ii(t).
struct StateRow {
  std::int64_t step = 0;
  int agent_id = 0;  ///< 1-based
  core::AgentState state;
  core::Reference ref;
  /// u(t) [m/s^2] and the internal delay tau_ii(t) [steps] used for it; absent (written as empty
  /// fields) when unknown, e.g. in a recording that ends before the agent's next state.
  std::optional<core::Vec3> input;
  std::optional<int> internal_delay;
};

/// Writes one row per agent per step: step, t_s, agent (1-based), state, reference, error
/// e = x - r, input, internal delay. Numbers with precision 17, so values round-trip exactly.
class StatesCsvWriter {
 public:
  /// @throws std::runtime_error if the file cannot be created.
  StatesCsvWriter(const std::string& path, double sigma_s);
  /// The rows of every agent at the view's step.
  void Write(const core::StepView& view);
  /// One row (the ground station's export writes recordings through this, in the same format).
  void WriteRow(const StateRow& row);

 private:
  std::ofstream out_;
  double sigma_s_;
};

/// One row of links.csv: the undirected link i-j (1-based, in base-graph edge order) at step t.
struct LinkRow {
  std::int64_t step = 0;
  int i = 0;
  int j = 0;
  bool alive = false;
  int delay_ij = 0;  ///< channel delay i -> j [steps]; not written when the link is down
  int delay_ji = 0;  ///< channel delay j -> i [steps]; not written when the link is down
};

/// Writes one row per base link per step: step, i, j (1-based), alive, delay_ij, delay_ji (steps;
/// the delay applied to samples i->j and j->i when the link is alive, else empty).
class LinksCsvWriter {
 public:
  explicit LinksCsvWriter(const std::string& path);
  /// The rows of every base link at the view's step.
  void Write(const core::StepView& view);
  void WriteRow(const LinkRow& row);

 private:
  std::ofstream out_;
};

/// The summary as one JSON object (the same keys everywhere a summary is printed).
nlohmann::json SummaryToJson(const core::SimulationSummary& s);
/// Sample verdict counts as {"accepted": n, "non_finite": n, ...} (every verdict, zeros too).
nlohmann::json VerdictsToJson(const core::SampleCounters& c);
/// Writes `value` to `path` (indented, one trailing newline). @throws std::runtime_error on
/// failure.
void WriteJsonFile(const std::string& path, const nlohmann::json& value);
/// The summary as readable lines.
std::string FormatSummary(const core::SimulationSummary& s);

}  // namespace skein::cli

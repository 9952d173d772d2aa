#pragma once
/// @file
/// The files and JSON a run produces: the per-step state CSV, the link-state CSV and the summary
/// JSON, shared by skein-sim and (later) the ground station's export.

#include <fstream>
#include <string>

#include "skein/cli/output.h"
#include "skein/core/simulator.h"
#include "skein/core/summary.h"

namespace skein::cli {

/// Writes one row per agent per step: step, t_s, agent (1-based), state, reference, error, input.
class StatesCsvWriter {
 public:
  /// @throws std::runtime_error if the file cannot be created.
  StatesCsvWriter(const std::string& path, double sigma_s);
  void Write(const core::StepView& view);

 private:
  std::ofstream out_;
  double sigma_s_;
};

/// Writes one row per base link per step: step, i, j (1-based), alive, delay_ij, delay_ji (steps;
/// the delay applied to samples i->j and j->i when the link is alive, else empty).
class LinksCsvWriter {
 public:
  explicit LinksCsvWriter(const std::string& path);
  void Write(const core::StepView& view);

 private:
  std::ofstream out_;
};

/// The summary as one JSON object (the same keys everywhere a summary is printed).
void WriteSummaryJson(JsonWriter& w, const core::SimulationSummary& s);
/// The summary as readable lines.
std::string FormatSummary(const core::SimulationSummary& s);

}  // namespace skein::cli

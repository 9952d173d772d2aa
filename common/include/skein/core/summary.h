#pragma once
/// @file
/// The formation-error summary of a run (RMS over the last 20% of steps, maximum error, divergence
/// detection), built step by step so that the simulator and a live recorder share it.

#include <cstdint>
#include <span>

#include "skein/core/controller.h"
#include "skein/core/formation.h"

namespace skein::core {

/// e_i(t) = x_i(t) - r_ix(t) (position part of xi_i - f_i - h_i), |.| the Euclidean norm [m].
struct SimulationSummary {
  std::int64_t steps = 0;
  int num_agents = 0;
  std::int64_t tail_start_step = 0;  ///< first step of the last 20% window
  double rms_error_tail_m = 0.0;     ///< sqrt(mean over tail steps and agents of |e|^2)
  double max_error_tail_m = 0.0;
  double max_error_m = 0.0;        ///< over the whole run
  double final_rms_error_m = 0.0;  ///< RMS over agents at the last recorded step
  /// log(RMS of second half of the tail / RMS of first half) per step; > 0 means growing.
  double tail_growth_per_step = 0.0;
  bool diverged = false;  ///< non-finite state or |e| above the threshold
  std::int64_t divergence_step = -1;
  double links_alive_fraction = 0.0;  ///< mean fraction of base links alive per step
};

/// Accumulates SimulationSummary for a run of known length.
class SummaryBuilder {
 public:
  SummaryBuilder(int num_agents, std::int64_t steps, double divergence_threshold_m);

  /// Adds step `step` (0-based, in order). links_alive/links_total may be 0/0 for no graph.
  void Add(std::int64_t step, std::span<const AgentState> states, std::span<const Reference> refs,
           int links_alive, int links_total);
  bool diverged() const { return summary_.diverged; }
  SimulationSummary Finish() const;

 private:
  SimulationSummary summary_;
  double divergence_threshold_m_;
  std::int64_t half_step_;
  double tail_sq_first_ = 0.0, tail_sq_second_ = 0.0;
  std::int64_t tail_n_first_ = 0, tail_n_second_ = 0;
  double links_sum_ = 0.0;
  std::int64_t added_ = 0;
};

}  // namespace skein::core

#include "skein/core/summary.h"

#include <algorithm>
#include <cmath>

namespace skein::core {

SummaryBuilder::SummaryBuilder(int num_agents, std::int64_t steps, double divergence_threshold_m)
    : divergence_threshold_m_(divergence_threshold_m) {
  summary_.steps = steps;
  summary_.num_agents = num_agents;
  const std::int64_t tail = std::max<std::int64_t>(1, (steps + 4) / 5);  // ceil(20%)
  summary_.tail_start_step = steps - tail;
  half_step_ = summary_.tail_start_step + tail / 2;
}

void SummaryBuilder::Add(std::int64_t step, std::span<const AgentState> states,
                         std::span<const Reference> refs, int links_alive, int links_total) {
  ++added_;
  double sum_sq = 0.0;
  bool finite = true;
  for (std::size_t i = 0; i < states.size(); ++i) {
    double e2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double e = states[i].pos[a] - refs[i].pos[a];
      e2 += e * e;
      finite = finite && std::isfinite(states[i].pos[a]) && std::isfinite(states[i].vel[a]);
    }
    const double e = std::sqrt(e2);
    summary_.max_error_m = std::max(summary_.max_error_m, e);
    if (step >= summary_.tail_start_step) {
      summary_.max_error_tail_m = std::max(summary_.max_error_tail_m, e);
    }
    if (!finite || !(e <= divergence_threshold_m_)) finite = false;
    sum_sq += e2;
  }
  if (!finite && !summary_.diverged) {
    summary_.diverged = true;
    summary_.divergence_step = step;
    summary_.max_error_m = INFINITY;
  }
  if (step >= summary_.tail_start_step) {
    if (step < half_step_) {
      tail_sq_first_ += sum_sq;
      tail_n_first_ += static_cast<std::int64_t>(states.size());
    } else {
      tail_sq_second_ += sum_sq;
      tail_n_second_ += static_cast<std::int64_t>(states.size());
    }
  }
  summary_.final_rms_error_m =
      std::sqrt(sum_sq / static_cast<double>(std::max<std::size_t>(1, states.size())));
  if (links_total > 0) links_sum_ += static_cast<double>(links_alive) / links_total;
}

SimulationSummary SummaryBuilder::Finish() const {
  SimulationSummary s = summary_;
  const double n = static_cast<double>(tail_n_first_ + tail_n_second_);
  s.rms_error_tail_m = n > 0 ? std::sqrt((tail_sq_first_ + tail_sq_second_) / n) : NAN;
  if (tail_n_first_ > 0 && tail_n_second_ > 0 && tail_sq_first_ > 0.0) {
    const double first = std::sqrt(tail_sq_first_ / static_cast<double>(tail_n_first_));
    const double second = std::sqrt(tail_sq_second_ / static_cast<double>(tail_n_second_));
    const double dt = static_cast<double>(s.steps - s.tail_start_step) / 2.0;
    s.tail_growth_per_step = std::log(second / first) / dt;
  }
  if (s.diverged) s.rms_error_tail_m = INFINITY;
  s.links_alive_fraction = added_ > 0 ? links_sum_ / static_cast<double>(added_) : 0.0;
  return s;
}

}  // namespace skein::core

#pragma once
/// @file
/// The ground station's live tracker (pure; no DDS): it collects the accepted agent states and link
/// statuses as they arrive, closes steps in order, and feeds each closed step to a
/// core::SummaryBuilder, so that its summary has the same fields and, for the same states, the same
/// numbers as skein-sim's. It also keeps the counts shown on the status line.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skein/core/reference.h"
#include "skein/core/sample_check.h"
#include "skein/core/summary.h"
#include "skein/core/swarm_spec.h"

namespace skein::ground {

/// Step t (0 <= t < num_steps) of the run is closed, and added to the summary with the states
/// xi_i(t) that arrived and r_i(t) from core::ReferenceModel, when
/// - some source (an agent or the link status) has reported step t or later, and
/// - no source is still awaited for t: every agent has sent xi(t), or a later step, or has been
///   silent for longer than `step_timeout_s`; the link status of t has arrived, or a later one
///   has, or none has arrived for `step_timeout_s` (or the graph has no links);
/// - or the step has been the oldest open one for `step_timeout_s`.
/// Agent-steps missing when their step closes count as drops. Samples of closed steps are ignored
/// (the recorder still stores them). The state of step num_steps only marks the agent finished.
/// Times are monotonic seconds supplied by the caller.
class LiveView {
 public:
  /// @param start_s the time the tracker starts (sources count as heard at that time).
  LiveView(const core::SwarmSpec& spec, double step_timeout_s, double start_s);

  /// An accepted state xi(step) of agent `agent_id` (1-based); `finished` if the agent flagged
  /// its mission finished.
  void AddState(int agent_id, std::int64_t step, const core::AgentState& xi, bool finished,
                double now_s);
  /// The link status of `step`: `links_alive` of `links_total` links up.
  void AddLinkStatus(std::int64_t step, int links_alive, int links_total, double now_s);
  /// Counts the verdict of every sample checked (accepted ones too).
  void AddVerdict(core::SampleVerdict v) { counters_.Add(v); }

  /// Closes the steps that are ready (see the class comment), in order.
  /// @returns the number of steps closed.
  int Poll(double now_s);
  /// Closes every remaining step and returns the summary of the run.
  core::SimulationSummary Finish();

  /// True when every agent has sent the state of step num_steps or flagged finished.
  bool all_finished() const;
  /// True when at least one agent finished and every other one is lost: it reported, then fell
  /// silent for longer than `step_timeout_s` (e.g. killed mid-run). Agents that never reported
  /// keep the mission open.
  bool mission_over(double now_s) const;
  /// Agents (1-based) not finished yet, with the last step heard from each (-1: never).
  std::vector<std::pair<int, std::int64_t>> unfinished_agents() const;
  /// The unfinished agents that are lost (see mission_over), with their last step.
  std::vector<std::pair<int, std::int64_t>> lost_agents(double now_s) const;

  std::int64_t num_steps() const { return num_steps_; }
  std::int64_t steps_closed() const { return next_step_; }
  std::uint64_t drops() const { return drops_; }
  const core::SampleCounters& counters() const { return counters_; }
  /// RMS over agents of |x_i - r_i| at the last closed step with states [m]; absent before.
  std::optional<double> last_rms_error_m() const { return last_rms_m_; }

  /// "step 412/2000  rms 0.0123 m  links 3/4  drops 0  rejected 0": steps closed, the RMS error
  /// of the last closed step (%.3g; "-" before any), the newest link status ("-" before any),
  /// missing agent-steps and rejected samples.
  std::string StatusLine() const;

 private:
  struct StepData {
    std::vector<std::optional<core::AgentState>> states;  // per agent, 0-based
    std::optional<std::pair<int, int>> links;             // alive, total
  };
  struct Source {
    std::int64_t latest_step = -1;
    double last_heard_s = 0.0;
  };

  StepData& Slot(std::int64_t step);
  bool Awaited(const Source& s, bool has_data, std::int64_t step, double now_s) const;
  bool Lost(int i, double now_s) const;
  bool Ready(std::int64_t step, double now_s) const;
  void Close(std::int64_t step);

  int num_agents_;
  std::int64_t num_steps_;
  double step_timeout_s_;
  bool has_links_;
  core::ReferenceModel reference_;
  core::SummaryBuilder summary_;
  std::map<std::int64_t, StepData> open_;
  std::vector<Source> agents_;
  std::vector<bool> finished_;
  Source link_source_;
  std::int64_t max_seen_step_ = -1;
  std::int64_t next_step_ = 0;
  double front_since_s_;
  std::optional<std::pair<int, int>> newest_links_;
  std::int64_t newest_links_step_ = -1;
  std::uint64_t drops_ = 0;
  core::SampleCounters counters_;
  std::optional<double> last_rms_m_;
  std::vector<core::AgentState> scratch_states_;
  std::vector<core::Reference> scratch_refs_;
};

}  // namespace skein::ground

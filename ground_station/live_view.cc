#include "ground_station/live_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace skein::ground {

LiveView::LiveView(const core::SwarmSpec& spec, double step_timeout_s, double start_s)
    : num_agents_(spec.num_agents),
      num_steps_(spec.steps),
      step_timeout_s_(step_timeout_s),
      has_links_(!spec.edges.empty()),
      reference_(spec),
      summary_(spec.num_agents, spec.steps, spec.divergence_threshold_m),
      agents_(static_cast<std::size_t>(spec.num_agents), Source{-1, start_s}),
      finished_(static_cast<std::size_t>(spec.num_agents), false),
      link_source_{-1, start_s},
      front_since_s_(start_s) {}

LiveView::StepData& LiveView::Slot(std::int64_t step) {
  StepData& d = open_[step];
  if (d.states.empty()) d.states.resize(static_cast<std::size_t>(num_agents_));
  return d;
}

void LiveView::AddState(int agent_id, std::int64_t step, const core::AgentState& xi, bool finished,
                        double now_s) {
  if (agent_id < 1 || agent_id > num_agents_ || step < 0) return;
  const auto i = static_cast<std::size_t>(agent_id - 1);
  agents_[i].latest_step = std::max(agents_[i].latest_step, step);
  agents_[i].last_heard_s = now_s;
  if (finished || step >= num_steps_) finished_[i] = true;
  if (max_seen_step_ < next_step_ && step >= next_step_) front_since_s_ = now_s;
  max_seen_step_ = std::max(max_seen_step_, step);
  if (step >= next_step_ && step < num_steps_) Slot(step).states[i] = xi;
}

void LiveView::AddLinkStatus(std::int64_t step, int links_alive, int links_total, double now_s) {
  if (step < 0) return;
  link_source_.latest_step = std::max(link_source_.latest_step, step);
  link_source_.last_heard_s = now_s;
  if (step >= newest_links_step_) {
    newest_links_step_ = step;
    newest_links_ = std::make_pair(links_alive, links_total);
  }
  if (max_seen_step_ < next_step_ && step >= next_step_) front_since_s_ = now_s;
  max_seen_step_ = std::max(max_seen_step_, step);
  if (step >= next_step_ && step < num_steps_) {
    Slot(step).links = std::make_pair(links_alive, links_total);
  }
}

bool LiveView::Awaited(const Source& s, bool has_data, std::int64_t step, double now_s) const {
  return !has_data && s.latest_step < step && now_s - s.last_heard_s <= step_timeout_s_;
}

bool LiveView::Ready(std::int64_t step, double now_s) const {
  if (max_seen_step_ < step) return false;
  if (now_s - front_since_s_ >= step_timeout_s_) return true;
  const auto it = open_.find(step);
  const StepData* d = it == open_.end() ? nullptr : &it->second;
  for (int i = 0; i < num_agents_; ++i) {
    const bool has = d != nullptr && d->states[i].has_value();
    if (Awaited(agents_[i], has, step, now_s)) return false;
  }
  const bool has_links = d != nullptr && d->links.has_value();
  return !has_links_ || !Awaited(link_source_, has_links, step, now_s);
}

void LiveView::Close(std::int64_t step) {
  scratch_states_.clear();
  scratch_refs_.clear();
  std::pair<int, int> links{0, 0};
  const auto it = open_.find(step);
  if (it != open_.end()) {
    const StepData& d = it->second;
    for (int i = 0; i < num_agents_; ++i) {
      if (!d.states[i]) continue;
      scratch_states_.push_back(*d.states[i]);
      scratch_refs_.push_back(reference_.At(i, step));
    }
    if (d.links) links = *d.links;
  }
  drops_ += static_cast<std::uint64_t>(num_agents_) - scratch_states_.size();
  if (!scratch_states_.empty()) {
    summary_.Add(step, scratch_states_, scratch_refs_, links.first, links.second);
    double sum_sq = 0.0;
    for (std::size_t k = 0; k < scratch_states_.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        const double e = scratch_states_[k].pos[a] - scratch_refs_[k].pos[a];
        sum_sq += e * e;
      }
    }
    last_rms_m_ = std::sqrt(sum_sq / static_cast<double>(scratch_states_.size()));
  }
  if (it != open_.end()) open_.erase(it);
}

int LiveView::Poll(double now_s) {
  int closed = 0;
  while (next_step_ < num_steps_ && Ready(next_step_, now_s)) {
    Close(next_step_);
    ++next_step_;
    ++closed;
    // The next step has been waited for since now if anything for it (or later) is in.
    front_since_s_ = now_s;
  }
  return closed;
}

core::SimulationSummary LiveView::Finish() {
  for (; next_step_ < num_steps_; ++next_step_) Close(next_step_);
  return summary_.Finish();
}

bool LiveView::all_finished() const {
  return std::all_of(finished_.begin(), finished_.end(), [](bool f) { return f; });
}

bool LiveView::Lost(int i, double now_s) const {
  return !finished_[i] && agents_[i].latest_step >= 0 &&
         now_s - agents_[i].last_heard_s > step_timeout_s_;
}

bool LiveView::mission_over(double now_s) const {
  bool any_finished = false;
  for (int i = 0; i < num_agents_; ++i) {
    if (finished_[i]) {
      any_finished = true;
    } else if (!Lost(i, now_s)) {
      return false;
    }
  }
  return any_finished;
}

std::vector<std::pair<int, std::int64_t>> LiveView::lost_agents(double now_s) const {
  std::vector<std::pair<int, std::int64_t>> out;
  for (int i = 0; i < num_agents_; ++i) {
    if (Lost(i, now_s)) out.emplace_back(i + 1, agents_[i].latest_step);
  }
  return out;
}

std::vector<std::pair<int, std::int64_t>> LiveView::unfinished_agents() const {
  std::vector<std::pair<int, std::int64_t>> out;
  for (int i = 0; i < num_agents_; ++i) {
    if (!finished_[i]) out.emplace_back(i + 1, agents_[i].latest_step);
  }
  return out;
}

std::string LiveView::StatusLine() const {
  char rms[32] = "-";
  if (last_rms_m_) std::snprintf(rms, sizeof rms, "%.3g", *last_rms_m_);
  char links[32] = "-";
  if (newest_links_)
    std::snprintf(links, sizeof links, "%d/%d", newest_links_->first, newest_links_->second);
  char buf[256];
  std::snprintf(buf, sizeof buf, "step %lld/%lld  rms %s m  links %s  drops %llu  rejected %llu",
                static_cast<long long>(next_step_), static_cast<long long>(num_steps_), rms, links,
                static_cast<unsigned long long>(drops_),
                static_cast<unsigned long long>(counters_.rejected()));
  return buf;
}

}  // namespace skein::ground

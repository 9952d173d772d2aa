#include "skein/core/history.h"

namespace skein::core {
namespace {

std::size_t SlotOf(std::int64_t step, std::size_t n) {
  const auto m = static_cast<std::int64_t>(n);
  return static_cast<std::size_t>(((step % m) + m) % m);
}

}  // namespace

StateHistory::StateHistory(int tau_m)
    : tau_m_(tau_m), slots_(static_cast<std::size_t>(tau_m) + 2) {}

void StateHistory::Put(std::int64_t step, const AgentState& state) {
  Slot& s = slots_[SlotOf(step, slots_.size())];
  s.step = step;
  s.valid = true;
  s.state = state;
  if (!newest_ || step > *newest_) newest_ = step;
}

void StateHistory::FillBefore(std::int64_t step, const AgentState& state) {
  for (std::int64_t k = step - static_cast<std::int64_t>(slots_.size()) + 1; k < step; ++k) {
    Slot& s = slots_[SlotOf(k, slots_.size())];
    s.step = k;
    s.valid = true;
    s.state = state;
  }
}

SampleStatus StateHistory::Lookup(std::int64_t now, int delay, AgentState* out) const {
  if (delay < 0) return SampleStatus::kFuture;
  if (delay > tau_m_) return SampleStatus::kTooOld;
  const std::int64_t step = now - delay;
  const Slot& s = slots_[SlotOf(step, slots_.size())];
  if (!s.valid || s.step != step) return SampleStatus::kMissing;
  *out = s.state;
  return SampleStatus::kOk;
}

std::optional<std::int64_t> StateHistory::newest_step() const { return newest_; }

}  // namespace skein::core

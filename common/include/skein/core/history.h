#pragma once
/// @file
/// A bounded history of one agent's samples that answers "xi_j(t - tau)" for tau <= tau_m, or says
/// clearly that the sample is too old or missing, in which case the link counts as down.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "skein/core/controller.h"

namespace skein::core {

/// Why a lookup gave no sample.
enum class SampleStatus { kOk, kTooOld, kMissing, kFuture };

/// Ring buffer of (step, state) with room for tau_m + 2 steps (the sample of step t+1 is written
/// while t - tau_m may still be read).
class StateHistory {
 public:
  explicit StateHistory(int tau_m);

  int tau_m() const { return tau_m_; }
  /// Stores the sample of `step`. Older samples in the same slot are overwritten.
  void Put(std::int64_t step, const AgentState& state);
  /// Fills the steps before `step` with `state` (the constant initial function for t < 0).
  void FillBefore(std::int64_t step, const AgentState& state);

  /// The sample of step now - delay. kTooOld if delay > tau_m (or < 0: kFuture), kMissing if that
  /// step was never stored or has been overwritten.
  SampleStatus Lookup(std::int64_t now, int delay, AgentState* out) const;

  /// The newest step stored, if any.
  std::optional<std::int64_t> newest_step() const;

  /// The ring slot of `step` in every history built with `tau_m` (tau_m + 2 slots). All agents
  /// share it, so a caller that looks up many histories at one step computes it once.
  static std::size_t SlotIndex(std::int64_t step, int tau_m) {
    const std::int64_t m = static_cast<std::int64_t>(tau_m) + 2;
    return static_cast<std::size_t>(((step % m) + m) % m);
  }

  /// Lookup(now, delay, out) given now_slot = SlotIndex(now, tau_m()): the same answers without a
  /// division per call, for the simulator's inner loop. The slot of now - delay is now_slot - delay
  /// modulo tau_m + 2, because 0 <= delay <= tau_m < tau_m + 2.
  SampleStatus LookupFrom(std::size_t now_slot, std::int64_t now, int delay,
                          AgentState* out) const {
    if (delay < 0) return SampleStatus::kFuture;
    if (delay > tau_m_) return SampleStatus::kTooOld;
    const std::int64_t step = now - delay;
    // Written as a select of two indices so that the compiler emits a conditional move: delay is
    // random, and a branch on it would be mispredicted about once per lookup.
    const std::size_t size = slots_.size();
    const std::size_t back = now_slot + size - static_cast<std::size_t>(delay);  // in [1, 2 size)
    const Slot& s = slots_[back >= size ? back - size : back];
    if (!s.valid || s.step != step) return SampleStatus::kMissing;
    *out = s.state;
    return SampleStatus::kOk;
  }

 private:
  struct Slot {
    std::int64_t step = -1;
    bool valid = false;
    AgentState state;
  };
  int tau_m_;
  std::vector<Slot> slots_;
  std::optional<std::int64_t> newest_;
};

}  // namespace skein::core

#pragma once
/// @file
/// The desired time-varying formation f_i(t) (paper Section II and IV): the paper's circle as
/// printed, the consistent circle, a line, or explicit offsets.

#include <cstdint>
#include <vector>

#include "skein/core/swarm_spec.h"

namespace skein::core {

/// Position and velocity of a reference, per axis, in the world frame [m, m/s].
struct Reference {
  Vec3 pos{};
  Vec3 vel{};
};

/// sin and cos of omega*t, computed once per step and shared by all agents.
struct CirclePhase {
  double sin_wt = 0.0;
  double cos_wt = 1.0;
};

/// f_i(t) for every agent. The circle is P_i(t) = R [sin(wt + phi_i), cos(wt + phi_i), 0] with
/// w = 2 pi / period_steps and phi_i = 2 pi i / N (the paper's (i-1) pi/2 for N = 4, w = pi/24).
/// - kCirclePrinted: f_v(t) = (P(t) - P(t-1)) / sigma, a backward difference, as printed. It breaks
///   the design rule f_x(t+1) = f_x(t) + sigma f_v(t) and leaves a steady error (NOTES.md).
/// - kCircleConsistent: f_v(t) = (P(t+1) - P(t)) / sigma, so the rule holds exactly.
/// The angle sum is expanded (sin(a+b) = sin a cos b + cos a sin b) so that every process computes
/// bit-identical references from one sin/cos per step.
class Formation {
 public:
  /// @pre spec has been validated (offsets has N entries for kOffsets, period_steps >= 2).
  Formation(const FormationSpec& spec, int num_agents);

  /// The circle phase at `step` (unused by static formations).
  CirclePhase PhaseAt(std::int64_t step) const;
  /// The formation position P_i(t) given the phase of t (inline: the simulator calls it per agent
  /// per step).
  Vec3 Position(int i, const CirclePhase& ph) const {
    if (static_) return fixed_[i];
    return CirclePosition(radius_m_, fixed_[i], ph);
  }
  /// The circle's P_i(t) = [R sin(wt + phi_i), R cos(wt + phi_i), 0] from R, agent i's entry of
  /// circle_phases() and the phase of t: the one expression every process uses.
  static Vec3 CirclePosition(double radius_m, const Vec3& phase_i, const CirclePhase& ph) {
    const double sin_phi = phase_i[0];
    const double cos_phi = phase_i[1];
    return {radius_m * (ph.sin_wt * cos_phi + ph.cos_wt * sin_phi),
            radius_m * (ph.cos_wt * cos_phi - ph.sin_wt * sin_phi), 0.0};
  }
  bool is_static() const { return static_; }
  /// The circle's radius R and its per-agent [sin phi_i, cos phi_i, 0] (for loops over agents).
  double radius_m() const { return radius_m_; }
  const Vec3* circle_phases() const { return fixed_.data(); }

 private:
  FormationSpec::Kind kind_;
  double radius_m_;
  double omega_;
  bool static_;
  std::vector<Vec3> fixed_;  // static formations: offsets; circle: [sin phi, cos phi, 0]
};

}  // namespace skein::core

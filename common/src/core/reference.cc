#include "skein/core/reference.h"

#include "multiversion.h"

namespace skein::core {

ReferenceModel::ReferenceModel(const SwarmSpec& spec)
    : num_agents_(spec.num_agents),
      sigma_s_(spec.sigma_s),
      printed_(spec.formation.kind == FormationSpec::Kind::kCirclePrinted),
      formation_(spec.formation, spec.num_agents) {
  for (const TrajectorySpec& t : spec.deployment) trajectories_.emplace_back(t, spec.sigma_s);
}

Reference ReferenceModel::Combine(int i, std::int64_t step, const Vec3& p_now,
                                  const Vec3& p_other) const {
  // p_other is P(t-1) for the printed circle and P(t+1) otherwise (see Formation).
  Reference r;
  r.pos = p_now;
  if (!formation_.is_static()) {
    for (int a = 0; a < 3; ++a) {
      r.vel[a] = printed_ ? (p_now[a] - p_other[a]) / sigma_s_ : (p_other[a] - p_now[a]) / sigma_s_;
    }
  }
  if (!trajectories_.empty()) {
    const Reference h = trajectories_[i].At(step);
    for (int a = 0; a < 3; ++a) {
      r.pos[a] += h.pos[a];
      r.vel[a] += h.vel[a];
    }
  }
  return r;
}

Reference ReferenceModel::At(int i, std::int64_t step) const {
  const Vec3 now = formation_.Position(i, formation_.PhaseAt(step));
  const Vec3 other = formation_.Position(i, formation_.PhaseAt(printed_ ? step - 1 : step + 1));
  return Combine(i, step, now, other);
}

void ReferenceModel::FillAll(std::int64_t step, std::vector<Reference>* out) const {
  out->resize(num_agents_);
  FillRange(step, 0, num_agents_, out->data());
}

namespace {

// The circle without deployment trajectories, Combine() written out so that it vectorises over
// agents: the same operations on the same operands (Formation::CirclePosition), so the same bits.
// The formation's radius and phases are copied to locals and `out` is restrict so that its stores
// cannot alias them.
template <bool kPrinted>
SKEIN_FLOAT_CLONES void FillCircle(double radius_m, const Vec3* __restrict phase, double sigma_s,
                                   CirclePhase now, CirclePhase other, int begin, int end,
                                   Reference* __restrict out) {
  for (int i = begin; i < end; ++i) {
    const Vec3 p_now = Formation::CirclePosition(radius_m, phase[i], now);
    const Vec3 p_other = Formation::CirclePosition(radius_m, phase[i], other);
    Reference& r = out[i];
#pragma GCC unroll 3
    for (int a = 0; a < 3; ++a) {
      r.pos[a] = p_now[a];
      r.vel[a] = (kPrinted ? p_now[a] - p_other[a] : p_other[a] - p_now[a]) / sigma_s;
    }
  }
}

}  // namespace

void ReferenceModel::FillRange(std::int64_t step, int begin, int end, Reference* out) const {
  const CirclePhase now = formation_.PhaseAt(step);
  const CirclePhase other = formation_.PhaseAt(printed_ ? step - 1 : step + 1);
  if (trajectories_.empty() && !formation_.is_static()) {
    if (printed_) {
      FillCircle<true>(formation_.radius_m(), formation_.circle_phases(), sigma_s_, now, other,
                       begin, end, out);
    } else {
      FillCircle<false>(formation_.radius_m(), formation_.circle_phases(), sigma_s_, now, other,
                        begin, end, out);
    }
    return;
  }
  for (int i = begin; i < end; ++i) {
    out[i] = Combine(i, step, formation_.Position(i, now), formation_.Position(i, other));
  }
}

}  // namespace skein::core

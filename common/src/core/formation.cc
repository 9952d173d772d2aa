#include "skein/core/formation.h"

#include <cmath>
#include <numbers>

namespace skein::core {

Formation::Formation(const FormationSpec& spec, int num_agents)
    : kind_(spec.kind),
      radius_m_(spec.radius_m),
      omega_(2.0 * std::numbers::pi / spec.period_steps),
      static_(spec.kind == FormationSpec::Kind::kLine ||
              spec.kind == FormationSpec::Kind::kOffsets) {
  fixed_.resize(num_agents);
  for (int i = 0; i < num_agents; ++i) {
    switch (kind_) {
      case FormationSpec::Kind::kOffsets:
        fixed_[i] = spec.offsets[i];
        break;
      case FormationSpec::Kind::kLine:
        for (int a = 0; a < 3; ++a) fixed_[i][a] = i * spec.spacing_m * spec.direction[a];
        break;
      case FormationSpec::Kind::kCirclePrinted:
      case FormationSpec::Kind::kCircleConsistent: {
        const double phi = 2.0 * std::numbers::pi * i / num_agents;
        fixed_[i] = {std::sin(phi), std::cos(phi), 0.0};
        break;
      }
    }
  }
}

CirclePhase Formation::PhaseAt(std::int64_t step) const {
  if (static_) return {};
  const double wt = omega_ * static_cast<double>(step);
  return {std::sin(wt), std::cos(wt)};
}

}  // namespace skein::core

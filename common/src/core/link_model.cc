#include "skein/core/link_model.h"

#include <cmath>
#include <stdexcept>

#include "draw_kernels.h"

namespace skein::core {

LinkModel::LinkModel(const LinkModelSpec& spec, const Topology& topology, std::uint64_t seed)
    : spec_(spec), seed_(seed), bad_(topology.num_edges(), 0) {
  for (const Edge& e : topology.edges()) entity_.push_back(LinkEntity(e.i, e.j));
  for (const std::uint64_t ent : entity_) {
    survival_hash_.push_back(EntityHash(DrawStream::kLinkSurvival, ent));
  }
}

void LinkModel::StepBernoulliRange(StepKey key, int begin, int end, std::uint8_t* alive) const {
  // ToUnit(d) < p  <=>  (d >> 11) < ceil(p 2^53): ToUnit is exact ((d >> 11) < 2^53 scaled by a
  // power of two), so the integer compare gives the same bits without an int -> double conversion.
  // p < 0 or NaN: ToUnit(d) < p is never true; p >= 1: always (ToUnit(d) < 1).
  const double p = spec_.p;
  const std::uint64_t threshold = !(p >= 0.0) ? 0
                                  : p >= 1.0  ? (std::uint64_t{1} << 53)
                                              : static_cast<std::uint64_t>(std::ceil(p * 0x1.0p53));
  kernels::DrawBelow(key, survival_hash_.data(), threshold, begin, end, alive);
}

double LinkModel::StationarySurvival(const LinkModelSpec& spec) {
  if (spec.kind == LinkModelSpec::Kind::kBernoulli) return spec.p;
  const double rate = spec.good_to_bad + spec.bad_to_good;
  const double pi_bad = rate > 0.0 ? spec.good_to_bad / rate : 0.0;
  return (1.0 - pi_bad) * spec.p_good + pi_bad * spec.p_bad;
}

void LinkModel::Step(std::int64_t step, std::vector<std::uint8_t>* alive) {
  const StepKey key = MakeStepKey(seed_, step);
  alive->resize(entity_.size());
  if (spec_.kind == LinkModelSpec::Kind::kBernoulli) {
    StepBernoulliRange(key, 0, static_cast<int>(entity_.size()), alive->data());
    return;
  }
  if (step != next_step_) {
    throw std::logic_error("LinkModel: Gilbert-Elliott links must be stepped in order");
  }
  ++next_step_;
  const double rate = spec_.good_to_bad + spec_.bad_to_good;
  const double pi_bad = rate > 0.0 ? spec_.good_to_bad / rate : 0.0;
  for (std::size_t e = 0; e < entity_.size(); ++e) {
    const double u = ToUnit(Draw(key, DrawStream::kLinkTransition, entity_[e]));
    if (step == 0) {
      bad_[e] = u < pi_bad;  // start in the stationary distribution
    } else if (bad_[e]) {
      bad_[e] = !(u < spec_.bad_to_good);
    } else {
      bad_[e] = u < spec_.good_to_bad;
    }
    const double p = bad_[e] ? spec_.p_bad : spec_.p_good;
    (*alive)[e] = ToUnit(Draw(key, DrawStream::kLinkSurvival, entity_[e])) < p;
  }
}

}  // namespace skein::core

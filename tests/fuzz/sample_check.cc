// libFuzzer target: the sample check (core::CheckSample, dds::CheckAgentState) on arbitrary
// limits, ids, steps, writer names and AgentState fields (any double: NaN, inf, subnormals).
// Besides crashes and UB (e.g. signed overflow in the step arithmetic), it checks the documented
// order of checks: an accepted sample is known, finite, in range, not spoofed, not future and
// not stale.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "skein/core/sample_check.h"
#include "skein/dds/participant.h"
#include "skein/dds/state_check.h"

namespace {

using skein::core::SampleVerdict;

void Require(bool ok) {
  if (!ok) std::abort();
}

void CheckAccepted(const skein::core::SampleLimits& l, int claimed, int writer,
                   std::int64_t sample_step, std::int64_t now_step,
                   const skein::core::AgentState& s) {
  Require(claimed >= 1 && claimed <= l.num_agents);
  for (int a = 0; a < 3; ++a) {
    Require(std::isfinite(s.pos[a]) && std::isfinite(s.vel[a]));
    Require(std::abs(s.pos[a]) <= l.max_abs_position_m);
    Require(std::abs(s.vel[a]) <= l.max_abs_velocity_mps);
  }
  Require(writer == 0 || writer == claimed);
  Require(sample_step >= 0 && sample_step <= now_step);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FuzzedDataProvider in(data, size);
  skein::core::SampleLimits limits;
  limits.num_agents = in.ConsumeIntegral<int>();
  limits.tau_m = in.ConsumeIntegral<int>();
  limits.max_abs_position_m = in.ConsumeFloatingPoint<double>();
  limits.max_abs_velocity_mps = in.ConsumeFloatingPoint<double>();
  const int claimed = in.ConsumeIntegral<int>();
  const int writer = in.ConsumeIntegral<int>();
  const auto sample_step = in.ConsumeIntegral<std::int64_t>();
  const auto now_step = in.ConsumeIntegral<std::int64_t>();
  skein::dds::StateReport report;
  report.agent_id = claimed;
  report.step = sample_step;
  for (int a = 0; a < 3; ++a) {
    // Raw bit patterns, so every NaN payload and infinity is reachable.
    report.state.pos[a] = in.ConsumeFloatingPoint<double>();
    report.state.vel[a] = in.ConsumeFloatingPoint<double>();
  }
  const std::string writer_name = in.ConsumeRemainingBytesAsString();

  const SampleVerdict v =
      skein::core::CheckSample(limits, claimed, writer, sample_step, now_step, report.state);
  Require(static_cast<int>(v) >= 0 && static_cast<int>(v) < skein::core::kNumSampleVerdicts);
  Require(skein::core::VerdictName(v) != "?");
  if (v == SampleVerdict::kAccepted) {
    CheckAccepted(limits, claimed, writer, sample_step, now_step, report.state);
    // Not stale; 0 <= sample_step <= now_step, so the difference cannot overflow.
    Require(now_step - sample_step <= limits.tau_m);
  }

  // The DDS-side check parses the writer from its participant name.
  const SampleVerdict dv = skein::dds::CheckAgentState(limits, writer_name, report, now_step);
  Require(static_cast<int>(dv) >= 0 && static_cast<int>(dv) < skein::core::kNumSampleVerdicts);
  if (dv == SampleVerdict::kAccepted) {
    const auto parsed = skein::dds::ParseAgentParticipantName(writer_name);
    Require(parsed.has_value() && *parsed == claimed);
  }
  skein::core::SampleCounters counters;
  counters.Add(v);
  counters.Add(dv);
  Require(counters.rejected() <= 2);
  return 0;
}

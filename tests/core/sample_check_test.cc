#include "skein/core/sample_check.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace skein::core {
namespace {

const SampleLimits kLimits{4, 2, 1e6, 1e4};

AgentState Ok() {
  AgentState s;
  s.pos = {1, 2, 3};
  s.vel = {0.1, 0, 0};
  return s;
}

TEST(SampleCheckTest, AcceptsAFreshSampleFromItsOwnWriter) {
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 10, 10, Ok()), SampleVerdict::kAccepted);
  EXPECT_EQ(CheckSample(kLimits, 2, 0, 8, 10, Ok()), SampleVerdict::kAccepted);  // relayed, tau = 2
}

TEST(SampleCheckTest, RejectsEachKindOfBadSample) {
  AgentState nan = Ok();
  nan.pos[1] = std::numeric_limits<double>::quiet_NaN();
  AgentState inf = Ok();
  inf.vel[2] = std::numeric_limits<double>::infinity();
  AgentState far = Ok();
  far.pos[0] = 2e6;
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 10, 10, nan), SampleVerdict::kNonFinite);
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 10, 10, inf), SampleVerdict::kNonFinite);
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 10, 10, far), SampleVerdict::kOutOfRange);
  EXPECT_EQ(CheckSample(kLimits, 5, 5, 10, 10, Ok()), SampleVerdict::kUnknownId);
  EXPECT_EQ(CheckSample(kLimits, 0, 0, 10, 10, Ok()), SampleVerdict::kUnknownId);
  EXPECT_EQ(CheckSample(kLimits, 2, 3, 10, 10, Ok()), SampleVerdict::kSpoofed);
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 11, 10, Ok()), SampleVerdict::kFuture);
  EXPECT_EQ(CheckSample(kLimits, 2, 2, 7, 10, Ok()), SampleVerdict::kStale);  // 3 > tau_m
  SampleCounters c;
  c.Add(SampleVerdict::kAccepted);
  c.Add(SampleVerdict::kSpoofed);
  c.Add(SampleVerdict::kSpoofed);
  EXPECT_EQ(c.rejected(), 2u);
  EXPECT_EQ(c[SampleVerdict::kSpoofed], 2u);
  EXPECT_EQ(VerdictName(SampleVerdict::kFuture), "future");
}

}  // namespace
}  // namespace skein::core

#include "skein/core/history.h"

#include <gtest/gtest.h>

namespace skein::core {
namespace {

AgentState At(double x) {
  AgentState s;
  s.pos = {x, 0, 0};
  return s;
}

TEST(StateHistoryTest, AnswersWithinTauMAndRefusesOlderOrMissing) {
  StateHistory h(2);
  for (int t = 0; t <= 5; ++t) h.Put(t, At(t));
  AgentState out;
  ASSERT_EQ(h.Lookup(5, 0, &out), SampleStatus::kOk);
  EXPECT_EQ(out.pos[0], 5.0);
  ASSERT_EQ(h.Lookup(5, 2, &out), SampleStatus::kOk);
  EXPECT_EQ(out.pos[0], 3.0);
  EXPECT_EQ(h.Lookup(5, 3, &out), SampleStatus::kTooOld);
  EXPECT_EQ(h.Lookup(5, -1, &out), SampleStatus::kFuture);
  // Step 7 was never stored; its slot holds step 3 or 4 -> missing, not a stale sample.
  EXPECT_EQ(h.Lookup(7, 0, &out), SampleStatus::kMissing);
  EXPECT_EQ(h.Lookup(8, 2, &out), SampleStatus::kMissing);
  EXPECT_EQ(h.newest_step().value(), 5);
}

TEST(StateHistoryTest, GapsAreMissing) {
  StateHistory h(3);
  h.Put(10, At(10));
  h.Put(12, At(12));
  AgentState out;
  EXPECT_EQ(h.Lookup(12, 1, &out), SampleStatus::kMissing);
  EXPECT_EQ(h.Lookup(12, 2, &out), SampleStatus::kOk);
  EXPECT_EQ(out.pos[0], 10.0);
}

TEST(StateHistoryTest, InitialFunctionFillsNegativeSteps) {
  StateHistory h(2);
  h.Put(0, At(7));
  h.FillBefore(0, At(7));
  AgentState out;
  ASSERT_EQ(h.Lookup(0, 2, &out), SampleStatus::kOk);
  EXPECT_EQ(out.pos[0], 7.0);
  ASSERT_EQ(h.Lookup(1, 2, &out), SampleStatus::kOk);  // step -1
  EXPECT_EQ(out.pos[0], 7.0);
}

}  // namespace
}  // namespace skein::core

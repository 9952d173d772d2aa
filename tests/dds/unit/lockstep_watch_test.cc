// LockstepWatch: when a lockstep agent or the ground station gives up on netem, the clock: after
// the timeout without a tick, at once on an abort_reason, and never for ticks from anyone else.
#include "skein/dds/lockstep_watch.h"

#include <gtest/gtest.h>

#include "skein/dds/participant.h"

namespace skein::dds {
namespace {

constexpr std::int64_t kS = 1'000'000'000;

ClockTickReport Tick(std::int64_t step, std::string abort = "") {
  ClockTickReport t;
  t.step = step;
  t.abort_reason = std::move(abort);
  return t;
}

TEST(LockstepWatchTest, DefaultIsTheLeasePlusAMargin) {
  EXPECT_DOUBLE_EQ(DefaultNetemTimeoutS(3.0), 8.0);
}

TEST(LockstepWatchTest, TicksKeepItGoingAndSilenceEndsIt) {
  LockstepWatch w(8 * kS, 0);
  EXPECT_TRUE(w.OnTick(dds::kNetemParticipantName, Tick(0), 1 * kS));
  EXPECT_FALSE(w.Check(8 * kS));
  EXPECT_TRUE(w.OnTick(dds::kNetemParticipantName, Tick(1), 8 * kS));
  EXPECT_FALSE(w.Check(16 * kS));  // 8 s since the last tick: not more than the timeout
  // After the first tick a matched writer is no sign of life: a hung netem stays matched.
  w.OnMatched(1, 16 * kS);
  const std::optional<WatchEnd> end = w.Check(16 * kS + 1);
  ASSERT_TRUE(end);
  EXPECT_EQ(*end, WatchEnd::kNetemLost);
  EXPECT_NE(w.reason().find("netem"), std::string::npos) << w.reason();
  EXPECT_NE(w.reason().find("after step 1"), std::string::npos) << w.reason();
  EXPECT_EQ(w.last_step(), 1);
}

// netem exits after its "finished" ticks: its silence then is the mission's end, not a loss (the
// ground station, missing an agent's final state to a flood, once reported netem gone and exit 1).
TEST(LockstepWatchTest, AfterTheFinishedTickSilenceIsExpected) {
  LockstepWatch w(8 * kS, 0);
  ClockTickReport done = Tick(1500);
  done.finished = true;
  EXPECT_FALSE(w.finished());
  EXPECT_TRUE(w.OnTick(dds::kNetemParticipantName, done, 1 * kS));
  EXPECT_TRUE(w.finished());
  EXPECT_FALSE(w.Check(100 * kS));
}

TEST(LockstepWatchTest, BeforeTheFirstTickAMatchedNetemIsAlive) {
  LockstepWatch w(8 * kS, 0);
  w.OnMatched(1, 7 * kS);  // netem is there, waiting for the swarm
  EXPECT_FALSE(w.Check(14 * kS));
  w.OnMatched(0, 14 * kS);  // its participant is gone (lease expired)
  EXPECT_FALSE(w.Check(15 * kS));
  ASSERT_TRUE(w.Check(15 * kS + 1));
  EXPECT_NE(w.reason().find("no clock tick yet"), std::string::npos) << w.reason();
}

// A netem not matched yet after the mission may be in a stalled secured discovery that its
// recovery mends after 10 s: the start-up limit applies then, and the netem timeout once it has
// been matched (an agent that gave up after 8 s once failed dds.security in CI).
TEST(LockstepWatchTest, UntilNetemIsFirstMatchedTheStartUpLimitApplies) {
  LockstepWatch w(8 * kS, 0, 60 * kS);
  EXPECT_FALSE(w.Check(59 * kS));
  w.OnMatched(1, 59 * kS);
  w.OnMatched(0, 60 * kS);  // matched once, then gone: the netem timeout from now on
  EXPECT_FALSE(w.Check(67 * kS));
  ASSERT_TRUE(w.Check(67 * kS + 1));
  EXPECT_NE(w.reason().find("no clock tick yet"), std::string::npos) << w.reason();
  LockstepWatch never(8 * kS, 0, 60 * kS);
  EXPECT_FALSE(never.Check(60 * kS));
  ASSERT_TRUE(never.Check(60 * kS + 1));
  EXPECT_NE(never.reason().find("never matched"), std::string::npos) << never.reason();
}

TEST(LockstepWatchTest, AnAbortReasonEndsItAtOnce) {
  LockstepWatch w(8 * kS, 0);
  w.OnTick(dds::kNetemParticipantName, Tick(41), kS);
  EXPECT_FALSE(w.Check(kS));
  w.OnTick(dds::kNetemParticipantName, Tick(42, "agent 3 is gone"), kS);
  const std::optional<WatchEnd> end = w.Check(kS);
  ASSERT_TRUE(end);
  EXPECT_EQ(*end, WatchEnd::kAborted);
  EXPECT_EQ(w.reason(), "netem aborted the mission at step 42: agent 3 is gone");
}

TEST(LockstepWatchTest, TicksFromAnyoneButNetemAreIgnored) {
  LockstepWatch w(8 * kS, 0);
  EXPECT_FALSE(w.OnTick("skein_agent_2", Tick(5, "forged"), kS));
  EXPECT_FALSE(w.OnTick("", Tick(5), 7 * kS));
  EXPECT_FALSE(w.Check(8 * kS));
  EXPECT_TRUE(w.Check(8 * kS + 1));  // and they did not count as signs of life either
  EXPECT_EQ(*w.Check(8 * kS + 1), WatchEnd::kNetemLost);
}

}  // namespace
}  // namespace skein::dds

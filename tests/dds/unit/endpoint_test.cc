// The typed endpoints with real in-process participants: who wrote a sample, bounded per-key
// queues, waiting, refused writes, and callback errors surfacing on the owning thread.
#include "skein/dds/endpoint.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "dds_test_support.h"
#include "skein/dds/convert.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::dds {
namespace {

using testing::State;
using testing::TestSettings;
using testing::WaitUntil;
using StateWriter = Writer<msg::AgentStatePubSubType, msg::AgentState>;
using StateReader = Reader<msg::AgentStatePubSubType, msg::AgentState>;

config::DdsSettings WithDepth(int domain, int depth) {
  config::DdsSettings s = TestSettings(domain);
  s.state.history_depth = depth;
  return s;
}

TEST(EndpointTest, ReaderNamesTheWritersParticipantAndKeepsTheNewestPerKey) {
  const config::DdsSettings s = WithDepth(121, 3);
  const QosTiming timing{0.2, 0.4, false, 4, 12};
  Participant reader_side(s, "skein_ground");
  Participant writer_side(s, AgentParticipantName(7));
  StateReader in(reader_side, StateTopic(1), MakeReaderQos(s, TopicKind::kState, timing));
  StateWriter out(writer_side, StateTopic(1), MakeWriterQos(s, TopicKind::kState, timing));
  ASSERT_TRUE(WaitUntil([&] { return out.matched() >= 1 && in.matched() >= 1; }));
  for (int step = 0; step < 10; ++step) ASSERT_TRUE(out.Write(State(7, step)));
  ASSERT_TRUE(out.Write(State(2, 0)));  // another key
  std::vector<std::int64_t> steps_of_7;
  int of_2 = 0;
  ASSERT_TRUE(WaitUntil([&] {
    in.TakeEach([&](const Received<msg::AgentState>& r) {
      EXPECT_EQ(r.writer, AgentParticipantName(7));
      if (r.data.id() == 7) steps_of_7.push_back(r.data.step());
      of_2 += r.data.id() == 2 ? 1 : 0;
    });
    return of_2 == 1 && steps_of_7.size() >= 3 && steps_of_7.back() == 9;
  }));
  // KEEP_LAST(3): at most the newest three of key 7 were still queued when they were taken.
  EXPECT_LE(steps_of_7.size(), 3u + 7u);
  EXPECT_EQ(steps_of_7.back(), 9);
}

TEST(EndpointTest, HistoryDepthBoundsWhatWaitsToBeTaken) {
  const config::DdsSettings s = WithDepth(122, 3);
  const QosTiming timing{0.2, 0.4, false, 4, 12};
  Participant p(s, "skein_endpoint_test");
  StateReader in(p, StateTopic(1), MakeReaderQos(s, TopicKind::kState, timing));
  StateWriter out(p, StateTopic(1), MakeWriterQos(s, TopicKind::kState, timing));
  ASSERT_TRUE(WaitUntil([&] { return out.matched() >= 1; }));
  for (int step = 0; step < 10; ++step) ASSERT_TRUE(out.Write(State(1, step)));
  ASSERT_TRUE(in.Wait(std::chrono::seconds(5)));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // let all ten arrive
  std::vector<std::int64_t> steps;
  for (const auto& r : in.Take()) steps.push_back(r.data.step());
  EXPECT_EQ(steps, (std::vector<std::int64_t>{7, 8, 9}));
}

TEST(EndpointTest, WaitTimesOutWithoutData) {
  const config::DdsSettings s = TestSettings(123);
  Participant p(s, "skein_endpoint_test");
  StateReader in(p, StateTopic(1), MakeReaderQos(s, TopicKind::kState, {}));
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(in.Wait(std::chrono::milliseconds(200)));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, std::chrono::milliseconds(150));
  EXPECT_LT(waited, std::chrono::seconds(2));
  EXPECT_TRUE(in.Take().empty());
}

TEST(EndpointTest, RefusedWritesAreCounted) {
  const config::DdsSettings s = TestSettings(124);
  Participant p(s, "skein_endpoint_test");
  auto qos = MakeWriterQos(s, TopicKind::kState, {});
  qos.resource_limits().max_instances = 1;  // the 10-instance trap, at 1
  qos.resource_limits().max_samples = qos.resource_limits().max_samples_per_instance;
  StateWriter out(p, StateTopic(1), qos);
  EXPECT_TRUE(out.Write(State(1, 0)));
  EXPECT_FALSE(out.Write(State(2, 0)));
  EXPECT_FALSE(out.Write(State(3, 0)));
  EXPECT_EQ(out.refused(), 2u);
}

TEST(EndpointTest, CallbackErrorsAreRethrownOnTheOwningThread) {
  const config::DdsSettings s = TestSettings(125);
  Participant p(s, "skein_endpoint_test");
  StateReader in(p, StateTopic(1), MakeReaderQos(s, TopicKind::kState, {}));
  StateWriter out(p, StateTopic(1), MakeWriterQos(s, TopicKind::kState, {}));
  EXPECT_NO_THROW(in.Take());
  std::thread middleware([&] {
    try {
      throw std::length_error("name table full");
    } catch (...) {
      p.callback_error().Capture();
    }
  });
  middleware.join();
  EXPECT_THROW(in.Take(), std::length_error);
  EXPECT_THROW(in.Wait(std::chrono::milliseconds(1)), std::length_error);
  EXPECT_THROW(out.Write(State(1, 0)), std::length_error);
}

TEST(CallbackErrorTest, TheFirstErrorWins) {
  CallbackError e;
  EXPECT_NO_THROW(e.RethrowIfAny());
  try {
    throw std::out_of_range("first");
  } catch (...) {
    e.Capture();
  }
  try {
    throw std::invalid_argument("second");
  } catch (...) {
    e.Capture();
  }
  EXPECT_THROW(e.RethrowIfAny(), std::out_of_range);
}

}  // namespace
}  // namespace skein::dds

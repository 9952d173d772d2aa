// Who wrote a sample: the identity in the partition of the writer's publisher, fixed at the
// writer's discovery. In-process and without DDS Security (dds_test_support.h): the mechanism is
// the same, only the partition is then not backed by a certificate (tests/dds/test_security.py
// runs it secured).
#include <gtest/gtest.h>

#include <string>

#include "dds_test_support.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::dds {
namespace {

using testing::State;
using testing::TestSettings;
using testing::WaitUntil;
using StateWriter = Writer<msg::AgentStatePubSubType, msg::AgentState>;
using StateReader = Reader<msg::AgentStatePubSubType, msg::AgentState>;

// Writes step after step until the reader has taken one of `step` or later; returns its writer.
std::string WriterOfNextSample(StateWriter& out, StateReader& in, std::int64_t* step) {
  std::string writer = "<nothing received>";
  const std::int64_t first = *step;
  EXPECT_TRUE(WaitUntil([&] {
    out.Write(State(5, (*step)++));
    bool got = false;
    in.TakeEach([&](const Received<msg::AgentState>& r) {
      if (r.data.step() >= first) {
        writer = std::string(r.writer);
        got = true;
      }
    });
    return got;
  }));
  return writer;
}

TEST(ParticipantIdentityTest, TheWriterIsNamedByItsPublishersPartitionNotItsParticipantName) {
  config::DdsSettings s = TestSettings(128);
  Participant reader_side(s, "skein_ground");
  s.security.identity = AgentParticipantName(5);
  Participant writer_side(s, "a_name_that_proves_nothing");
  EXPECT_EQ(writer_side.identity(), AgentParticipantName(5));
  const QosTiming timing{0.2, 0.4, false, 8, 56};
  StateReader in(reader_side, StateTopic(1), MakeReaderQos(s, TopicKind::kState, timing));
  StateWriter out(writer_side, StateTopic(1), MakeWriterQos(s, TopicKind::kState, timing));
  ASSERT_TRUE(WaitUntil([&] { return out.matched() >= 1 && in.matched() >= 1; }));
  std::int64_t step = 0;
  EXPECT_EQ(WriterOfNextSample(out, in, &step), AgentParticipantName(5));
}

// Access-Permissions checks a partition change but leaves an accepted writer matched, so a writer
// that moves to another identity's partition after discovery must not be believed.
TEST(ParticipantIdentityTest, AWriterThatMovesToAnotherPartitionIsUnknownFromThenOn) {
  const config::DdsSettings s = TestSettings(129);
  Participant reader_side(s, "skein_ground");
  Participant writer_side(s, AgentParticipantName(3));
  const QosTiming timing{0.2, 0.4, false, 8, 56};
  StateReader in(reader_side, StateTopic(1), MakeReaderQos(s, TopicKind::kState, timing));
  StateWriter out(writer_side, StateTopic(1), MakeWriterQos(s, TopicKind::kState, timing));
  ASSERT_TRUE(WaitUntil([&] { return out.matched() >= 1 && in.matched() >= 1; }));
  std::int64_t step = 0;
  ASSERT_EQ(WriterOfNextSample(out, in, &step), AgentParticipantName(3));

  eprosima::fastdds::dds::PublisherQos qos = writer_side.publisher()->get_qos();
  qos.partition().clear();
  qos.partition().push_back(AgentParticipantName(2).c_str());
  ASSERT_EQ(writer_side.publisher()->set_qos(qos),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  // Once the reader has seen the change, every sample of that writer has an unknown writer.
  ASSERT_TRUE(WaitUntil([&] { return WriterOfNextSample(out, in, &step).empty(); }));
  EXPECT_EQ(WriterOfNextSample(out, in, &step), "");
}

}  // namespace
}  // namespace skein::dds

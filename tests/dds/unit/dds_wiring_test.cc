// The DDS wiring in one process: the link-sample content filter against payloads serialised by the
// fastddsgen-generated type support, the resource limits against Fast DDS itself, and the per-agent
// state topics behind one StateReaders (64 agents' states must all get through).

#include <gtest/gtest.h>

#include <chrono>
#include <set>
#include <thread>

#include <fastdds/dds/core/StackAllocatedSequence.hpp>
#include <fastdds/dds/topic/IContentFilter.hpp>

#include "skein/dds/endpoint.h"
#include "skein/dds/link_dst_filter.h"
#include "skein/dds/participant.h"
#include "skein/dds/state_readers.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace skein::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

SerializedPayload_t Serialize(msg::LinkSample sample) {
  msg::LinkSamplePubSubType type;
  SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return payload;
}

msg::LinkSample MakeSample(std::uint32_t src, std::uint32_t dst) {
  msg::LinkSample s;
  s.src(src);
  s.dst(dst);
  s.for_step(12);
  s.delay_steps(2);
  s.state().id(src);
  return s;
}

TEST(LinkDstFilter, ReadsDstFromGeneratedSerialisation) {
  for (const std::uint32_t dst : {1u, 2u, 63u, 70000u, 0xfffffffeu}) {
    const SerializedPayload_t p = Serialize(MakeSample(7, dst));
    const auto got = ReadLinkSampleDst(p.data, p.length);
    ASSERT_TRUE(got.has_value());
    EXPECT_EQ(*got, dst);
  }
}

TEST(LinkDstFilter, ReadsBigEndianAndRefusesWhatItCannotRead) {
  // CDR_BE header, src = 5, dst = 0x01020304, big endian.
  const unsigned char be[] = {0, 0, 0, 0, 0, 0, 0, 5, 1, 2, 3, 4};
  EXPECT_EQ(ReadLinkSampleDst(be, sizeof be), 0x01020304u);
  const unsigned char le[] = {0, 1, 0, 0, 5, 0, 0, 0, 4, 3, 2, 1};
  EXPECT_EQ(ReadLinkSampleDst(le, sizeof le), 0x01020304u);
  EXPECT_FALSE(ReadLinkSampleDst(le, 11).has_value());              // too short
  const unsigned char pl[] = {0, 3, 0, 0, 5, 0, 0, 0, 4, 3, 2, 1};  // PL_CDR_LE: not this layout
  EXPECT_FALSE(ReadLinkSampleDst(pl, sizeof pl).has_value());
  EXPECT_FALSE(ReadLinkSampleDst(nullptr, 12).has_value());
}

// Creates a filter through the factory, as Fast DDS does; nullptr if the factory refused.
fdds::IContentFilter* Create(const char* expression, std::vector<const char*> params) {
  fdds::StackAllocatedSequence<const char*, 4> seq;
  seq.length(static_cast<fdds::LoanableCollection::size_type>(params.size()));
  for (std::size_t k = 0; k < params.size(); ++k) {
    seq[static_cast<fdds::LoanableCollection::size_type>(k)] = params[k];
  }
  fdds::IContentFilter* f = nullptr;
  msg::LinkSamplePubSubType type;
  const auto rc = LinkDstFilterFactory().create_content_filter(
      kLinkDstFilterClass, "skein::msg::LinkSample", &type, expression, seq, f);
  return rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ? f : nullptr;
}

TEST(LinkDstFilter, EvaluatesOnlyItsOwnDst) {
  fdds::IContentFilter* f = Create(kLinkDstExpression, {"3"});
  ASSERT_NE(f, nullptr);
  const fdds::IContentFilter::FilterSampleInfo info;
  const fdds::IContentFilter::GUID_t guid;
  EXPECT_TRUE(f->evaluate(Serialize(MakeSample(2, 3)), info, guid));
  EXPECT_FALSE(f->evaluate(Serialize(MakeSample(3, 2)), info, guid));
  EXPECT_FALSE(f->evaluate(Serialize(MakeSample(3, 4)), info, guid));
  SerializedPayload_t unreadable(4);
  unreadable.length = 4;
  EXPECT_TRUE(f->evaluate(unreadable, info, guid));  // passes; the agent's own check decides
  LinkDstFilterFactory().delete_content_filter(kLinkDstFilterClass, f);
}

TEST(LinkDstFilter, RefusesOtherExpressionsAndBadParameters) {
  EXPECT_EQ(Create("src = %0", {"3"}), nullptr);
  EXPECT_EQ(Create(kLinkDstExpression, {}), nullptr);
  EXPECT_EQ(Create(kLinkDstExpression, {"3", "4"}), nullptr);
  EXPECT_EQ(Create(kLinkDstExpression, {"three"}), nullptr);
  EXPECT_EQ(Create(kLinkDstExpression, {"-1"}), nullptr);
  EXPECT_EQ(Create(kLinkDstExpression, {"3x"}), nullptr);
}

TEST(ResourceLimits, SizedFromTheSwarm) {
  config::TopicQos q;
  q.history_depth = 64;
  const ResourceLimits r = CalcResourceLimits(q, 64);
  EXPECT_EQ(r.max_instances, 2 * 64 + 8);
  EXPECT_EQ(r.max_samples_per_instance, 64);
  EXPECT_EQ(r.max_samples, (2 * 64 + 8) * 64);
  const ResourceLimits unknown = CalcResourceLimits(q, 0);
  EXPECT_EQ(unknown.max_instances, 0);  // Fast DDS: 0 = unlimited
  EXPECT_EQ(unknown.max_samples, 0);
  q.keep_all = true;
  EXPECT_EQ(CalcResourceLimits(q, 4).max_samples_per_instance, 400);
}

// One reader per agent topic behind one StateReaders: 64 agents' states all get through, and one
// wait wakes for any of them.
TEST(StateReaders, A64AgentSwarmsStatesAllGetThrough) {
  config::DdsSettings settings;
  settings.domain_id = 76;
  settings.transport = config::DdsSettings::Transport::kUdp;
  settings.security.enabled = false;  // the wiring, not security (dds_test_support.h)
  core::SwarmSpec spec;
  spec.num_agents = 64;
  const QosTiming timing = MakeQosTiming(spec, false);
  Participant p(settings, "skein_dds_wiring_test");
  StateReaders in(p, AllAgentIds(64), MakeReaderQos(settings, TopicKind::kState, timing));
  ASSERT_EQ(in.size(), 64u);
  using StateWriter = Writer<msg::AgentStatePubSubType, msg::AgentState>;
  std::vector<std::unique_ptr<StateWriter>> out;
  for (int id = 1; id <= 64; ++id) {
    out.push_back(std::make_unique<StateWriter>(
        p, StateTopic(id), MakeWriterQos(settings, TopicKind::kState, timing)));
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (in.matched() < 64 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(in.matched(), 64);
  EXPECT_FALSE(in.Wait(std::chrono::milliseconds(50)));  // nothing written yet
  for (std::uint32_t id = 1; id <= 64; ++id) {
    msg::AgentState m;
    m.id(id);
    m.step(0);
    EXPECT_TRUE(out[id - 1]->Write(m)) << "agent " << id;
  }
  std::set<std::uint32_t> seen;
  while (seen.size() < 64 && std::chrono::steady_clock::now() < until) {
    in.Wait(std::chrono::milliseconds(50));
    for (const auto& r : in.Take()) seen.insert(r.data.id());
  }
  EXPECT_EQ(seen.size(), 64u);
}

TEST(StateReaders, NeighbourIdsAreTheBaseGraphsOneBased) {
  const core::Topology ring(4, {{0, 1}, {1, 2}, {2, 3}, {3, 0}});
  EXPECT_EQ(NeighbourIds(ring, 1), (std::vector<int>{2, 4}));
  EXPECT_EQ(NeighbourIds(ring, 3), (std::vector<int>{2, 4}));
  EXPECT_EQ(AllAgentIds(3), (std::vector<int>{1, 2, 3}));
  EXPECT_TRUE(AllAgentIds(0).empty());
}

}  // namespace
}  // namespace skein::dds

// Stalled-discovery recovery: Participant::StalledPeers against real Fast DDS discovery (a peer is
// stalled while it has no endpoint, and no longer once it has one or is gone), and the retry loop
// RunRecreatingOnStall.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <string>
#include <vector>

#include "dds_test_support.h"
#include "skein/dds/discovery_stall.h"
#include "skein/dds/mission_wait.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"

namespace skein::dds {
namespace {

using testing::TestSettings;
using testing::WaitUntil;
using namespace std::chrono_literals;

bool Has(const std::vector<std::string>& names, const std::string& name) {
  return std::find(names.begin(), names.end(), name) != names.end();
}

TEST(DiscoveryStallTest, APeerIsStalledUntilOneOfItsEndpointsIsDiscovered) {
  const config::DdsSettings s = TestSettings(130);
  Participant watcher(s, kGroundParticipantName);
  Participant quiet(s, AgentParticipantName(3));
  // Discovered, with no endpoint at all: stalled for any age it has reached.
  ASSERT_TRUE(WaitUntil([&] { return Has(watcher.StalledPeers(0s), "skein_agent_3"); }));
  EXPECT_TRUE(watcher.StalledPeers(1h).empty()) << "not for an age it has not reached";
  EXPECT_THROW(ThrowIfDiscoveryStalled(watcher, 0s, "skein_agent_3"), DiscoveryStalled);
  EXPECT_NO_THROW(ThrowIfDiscoveryStalled(watcher, 0s, kNetemParticipantName)) << "another peer";
  EXPECT_NO_THROW(ThrowIfDiscoveryStalled(watcher)) << "not stalled for 10 s yet";
  MissionReader reader(quiet, kMissionTopic, MakeReaderQos(s, TopicKind::kMission, {}));
  EXPECT_TRUE(WaitUntil([&] { return watcher.StalledPeers(0s).empty(); }))
      << "its reader was discovered";
}

TEST(DiscoveryStallTest, APeerThatLeavesIsNoLongerStalled) {
  const config::DdsSettings s = TestSettings(131);
  Participant watcher(s, kNetemParticipantName);
  {
    Participant quiet(s, AgentParticipantName(4));
    ASSERT_TRUE(WaitUntil([&] { return Has(watcher.StalledPeers(0s), "skein_agent_4"); }));
  }
  EXPECT_TRUE(WaitUntil([&] { return watcher.StalledPeers(0s).empty(); }))
      << "a deleted participant is forgotten";
}

TEST(DiscoveryStallTest, RunsAgainOnAStallAndTheLastRunDoesNotRecover) {
  std::vector<bool> runs;
  const int code = RunRecreatingOnStall([&](bool recover) {
    runs.push_back(recover);
    if (recover) throw DiscoveryStalled("discovery stalled: skein_ground");
    return 7;
  });
  EXPECT_EQ(code, 7);
  ASSERT_EQ(runs.size(), static_cast<std::size_t>(kMaxDiscoveryRestarts) + 1);
  EXPECT_FALSE(runs.back());
  EXPECT_TRUE(std::all_of(runs.begin(), runs.end() - 1, [](bool r) { return r; }));
}

TEST(DiscoveryStallTest, ARunThatEndsIsNotRepeatedAndOtherErrorsPass) {
  int calls = 0;
  EXPECT_EQ(RunRecreatingOnStall([&](bool) { return ++calls; }), 1);
  calls = 0;
  EXPECT_THROW(RunRecreatingOnStall([&](bool) -> int {
                 ++calls;
                 throw std::runtime_error("cannot create DDS participant");
               }),
               std::runtime_error);
  EXPECT_EQ(calls, 1);
}

}  // namespace
}  // namespace skein::dds

// Stalled-discovery recovery: Participant::StalledPeers against real Fast DDS discovery (a peer is
// stalled while it has no endpoint, and no longer once it has one or is gone), and the retry loop
// RunRecreatingOnStall.

#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_support.h"
#include "skein/dds/discovery_stall.h"
#include "skein/dds/endpoint.h"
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

TEST(DiscoveryStallTest, NoPeerIsStalledWhileDiscoveryStillFindsNewEndpoints) {
  const config::DdsSettings s = TestSettings(133);
  Participant watcher(s, kGroundParticipantName);
  Participant quiet(s, AgentParticipantName(3));
  Participant busy(s, AgentParticipantName(5));
  ASSERT_TRUE(WaitUntil([&] { return Has(watcher.StalledPeers(0s), "skein_agent_3"); }));
  // A new reader every 200 ms, as endpoints trickle in from a large swarm: each is news, so the
  // quiet peer, older than the 2 s window after the first 2 s, is never called stalled.
  const auto qos = MakeReaderQos(s, TopicKind::kMission, {});
  std::vector<std::unique_ptr<MissionReader>> readers;
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (std::chrono::steady_clock::now() < until) {
    readers.push_back(std::make_unique<MissionReader>(busy, kMissionTopic, qos));
    std::this_thread::sleep_for(200ms);
    ASSERT_FALSE(Has(watcher.StalledPeers(2s), "skein_agent_3"))
        << "stalled after " << readers.size() << " new readers";
  }
  // Once discovery has been quiet for the window, the peer without endpoints is stalled.
  EXPECT_TRUE(WaitUntil([&] { return Has(watcher.StalledPeers(2s), "skein_agent_3"); }));
  EXPECT_FALSE(Has(watcher.StalledPeers(2s), "skein_agent_5")) << "it has endpoints";
}

// Secured: Fast DDS reports a participant without credentials as discovered, and then its
// authentication fails. Recreating our participant cannot give it credentials, so it is never a
// stalled peer: otherwise any unauthenticated participant in the domain would make every secured
// process rebuild its participant, and the swarm fall apart (an agent gives up on a netem that is
// away for 8 s).
TEST(DiscoveryStallTest, APeerThatFailsAuthenticationIsNeverStalled) {
  const std::string pki = ::testing::TempDir() + "skein_stall_test_pki";
  const std::string make_pki =
      std::string(SKEIN_PKI_TOOL) + " --dir '" + pki + "' --agents 1 --quiet";
  ASSERT_EQ(std::system(make_pki.c_str()), 0) << make_pki;
  config::DdsSettings secured = TestSettings(134);
  secured.security.enabled = true;
  secured.security.pki_dir = pki;
  Participant watcher(secured, kGroundParticipantName);
  Participant intruder(TestSettings(134), AgentParticipantName(2));  // no credentials at all
  // The control: a peer with credentials and no endpoints is stalled, so the check can see one.
  Participant quiet(secured, kNetemParticipantName);
  ASSERT_TRUE(WaitUntil([&] { return Has(watcher.StalledPeers(0s), kNetemParticipantName); }));
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < until) {
    ASSERT_FALSE(Has(watcher.StalledPeers(0s), AgentParticipantName(2)))
        << "a peer without credentials counted as stalled";
    std::this_thread::sleep_for(50ms);
  }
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

// A fast-discovery-server child on 127.0.0.1, killed when this goes out of scope.
class DiscoveryServer {
 public:
  DiscoveryServer(int id, int port) {
    const std::string id_text = std::to_string(id);
    const std::string port_text = std::to_string(port);
    std::vector<char*> argv = {const_cast<char*>(kBinary),           const_cast<char*>("-i"),
                               const_cast<char*>(id_text.c_str()),   const_cast<char*>("-l"),
                               const_cast<char*>("127.0.0.1"),       const_cast<char*>("-p"),
                               const_cast<char*>(port_text.c_str()), nullptr};
    if (posix_spawn(&pid_, kBinary, nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
  }
  ~DiscoveryServer() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    waitpid(pid_, nullptr, 0);
  }
  DiscoveryServer(const DiscoveryServer&) = delete;
  DiscoveryServer& operator=(const DiscoveryServer&) = delete;
  bool running() const { return pid_ > 0; }
  static constexpr const char* kBinary = "/usr/bin/fast-discovery-server";

 private:
  pid_t pid_ = -1;
};

TEST(DiscoveryStallTest, ADiscoveryServerIsNeverAStalledPeer) {
  if (access(DiscoveryServer::kBinary, X_OK) != 0) GTEST_SKIP() << "no fast-discovery-server";
  config::DdsSettings s = TestSettings(132);
  s.discovery = config::DdsSettings::Discovery::kServer;
  s.server_id = 7;
  s.server_port = 21132;
  const DiscoveryServer server(s.server_id, s.server_port);
  ASSERT_TRUE(server.running());
  // Clients of a server discover only the peers they share a topic with, and the server itself,
  // which has no endpoints of its own: it must not count as stalled.
  Participant ground(s, kGroundParticipantName);
  Participant agent(s, AgentParticipantName(3));
  const QosTiming timing{};
  Writer<msg::MissionPubSubType, msg::Mission> writer(
      ground, kMissionTopic, MakeWriterQos(s, TopicKind::kMission, timing));
  MissionReader reader(agent, kMissionTopic, MakeReaderQos(s, TopicKind::kMission, timing));
  ASSERT_TRUE(WaitUntil([&] { return writer.matched() == 1; })) << "matched through the server";
  EXPECT_TRUE(ground.StalledPeers(0s).empty()) << ground.StalledPeers(0s).front();
  EXPECT_TRUE(agent.StalledPeers(0s).empty()) << agent.StalledPeers(0s).front();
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

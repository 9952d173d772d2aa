// The agent's command line: defaults, the tick phase, the checks against the scenario, and the
// per-host override file (--host-config: id, interface, discovery server).
#include "agent/agent_options.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "agent/agent_node.h"
#include "skein/config/host.h"
#include "skein/config/load.h"
#include "skein/dds/participant.h"

namespace skein::agent {
namespace {

core::SwarmSpec Paper() {
  return config::LoadSwarmSpec(std::string(SKEIN_CONFIG_DIR) + "/paper_switching_tau2.yaml");
}

AgentOptions Parse(std::vector<std::string> args) {
  CLI::App app{"t", "skein-agent"};
  AgentOptions o;
  AddAgentOptions(app, &o);
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  app.parse(args);
  return o;
}

TEST(AgentOptionsTest, DefaultsAndParsing) {
  const AgentOptions o = Parse({"--config", "x.yaml", "--id", "3"});
  EXPECT_EQ(o.id, 3);
  EXPECT_EQ(o.mode, cli::RunMode::kLockstep);
  EXPECT_EQ(o.mission_timeout_s, 60.0);
  EXPECT_EQ(o.tick_phase, "spread");  // agents sharing cores do not all wake at once
  EXPECT_EQ(o.relay, RelayMode::kSamples);
  EXPECT_EQ(Parse({"--config", "x", "--id", "1", "--relay", "realization"}).relay,
            RelayMode::kRealization);
  EXPECT_THROW(Parse({"--config", "x", "--id", "1", "--relay", "both"}), CLI::ValidationError);
  EXPECT_FALSE(o.no_netem);
  const AgentOptions r = Parse({"--config", "x.yaml", "--id", "1", "--mode", "realtime",
                                "--no-netem", "--tick-phase", "spread", "--rt-priority", "50"});
  EXPECT_EQ(r.mode, cli::RunMode::kRealtime);
  EXPECT_TRUE(r.no_netem);
  EXPECT_EQ(r.rt_priority, 50);
  EXPECT_THROW(Parse({"--id", "1"}), CLI::RequiredError);
  EXPECT_THROW(Parse({"--config", "x", "--id", "1", "--mode", "fast"}), CLI::ValidationError);
  EXPECT_THROW(Parse({"--config", "x", "--id", "1", "--mission-timeout", "-1"}),
               CLI::ValidationError);
}

TEST(AgentOptionsTest, TickPhase) {
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 1, 4), 0.0);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 3, 4), 0.25);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("spread", 64, 64), 0.5 * 63 / 64);
  EXPECT_DOUBLE_EQ(ResolveTickPhase("0.125", 1, 4), 0.125);
  for (const char* bad : {"0.5", "-0.1", "abc", "0.1x", ""}) {
    EXPECT_THROW(ResolveTickPhase(bad, 1, 4), cli::UsageError) << bad;
  }
}

TEST(AgentOptionsTest, ChecksAgainstTheScenario) {
  const core::SwarmSpec spec = Paper();
  AgentOptions o;
  o.id = 4;
  EXPECT_NO_THROW(CheckAgentOptions(o, spec));
  o.id = 5;
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.id = 0;
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.id = 1;
  o.no_netem = true;  // lockstep needs netem's clock
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.mode = cli::RunMode::kRealtime;
  EXPECT_NO_THROW(CheckAgentOptions(o, spec));
  core::SwarmSpec tight = spec;
  tight.delays.t_m_s = 0.5 * spec.sigma_s;  // a neighbour's newest sample is already too old
  EXPECT_THROW(CheckAgentOptions(o, tight), cli::UsageError);
  o.relay = RelayMode::kRealization;  // with --no-netem: no netem draws to apply
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
  o.no_netem = false;
  EXPECT_NO_THROW(CheckAgentOptions(o, spec));
  o.mode = cli::RunMode::kLockstep;  // lockstep relays samples: netem is the clock
  EXPECT_THROW(CheckAgentOptions(o, spec), cli::UsageError);
}

TEST(AgentOptionsTest, HostConfigFlag) {
  const AgentOptions o = Parse({"--config", "x.yaml", "--host-config", "/etc/skein/host.yaml"});
  EXPECT_EQ(o.host_config_path, "/etc/skein/host.yaml");
  EXPECT_EQ(o.id, 0);  // not given: the host file must say it (ApplyHostId)
}

TEST(HostConfigTest, ValidFiles) {
  const config::HostConfig all = config::ParseHostConfig(
      "id: 3\ninterface: wlan0\ndiscovery_server: 192.168.1.10:11812\n", "host.yaml");
  EXPECT_EQ(all.source, "host.yaml");
  EXPECT_EQ(all.id, 3);
  EXPECT_EQ(all.interface, "wlan0");
  EXPECT_EQ(all.server, "192.168.1.10");
  EXPECT_EQ(all.port, 11812);
  const config::HostConfig no_port =
      config::ParseHostConfig("discovery_server: 10.0.0.1\ninterface: 10.0.0.7\n", "h");
  EXPECT_FALSE(no_port.id);
  EXPECT_EQ(no_port.interface, "10.0.0.7");
  EXPECT_EQ(no_port.server, "10.0.0.1");
  EXPECT_FALSE(no_port.port);
  // The shipped file (every key commented out) overrides nothing.
  const config::HostConfig shipped =
      config::LoadHostConfig(std::string(SKEIN_CONFIG_DIR) + "/../packaging/host.yaml");
  EXPECT_FALSE(shipped.id);
  EXPECT_TRUE(shipped.interface.empty());
  EXPECT_TRUE(shipped.server.empty());
}

TEST(HostConfigTest, HostileFilesNameTheKey) {
  struct Case {
    const char* yaml;
    const char* key;      // ConfigError::key_path
    const char* message;  // part of the reason
  };
  const Case cases[] = {
      {"id: 0\n", "id", ">= 1"},
      {"id: -3\n", "id", ">= 1"},
      {"id: 99999999999999999999\n", "id", ""},
      {"id: 2.5\n", "id", "integer"},
      {"id: \"3\"\n", "id", "integer"},
      {"id: [1, 2]\n", "id", ""},
      {"interface: \"\"\n", "interface", "interface name"},
      {"interface: wlan0; reboot\n", "interface", "interface name"},
      {"interface: ../../etc\n", "interface", "interface name"},
      {"interface: a_name_longer_than_15\n", "interface", "interface name"},
      {"interface: {a: 1}\n", "interface", ""},
      {"discovery_server: example.org\n", "discovery_server", "IPv4"},
      {"discovery_server: 256.1.1.1\n", "discovery_server", "IPv4"},
      {"discovery_server: 01.2.3.4\n", "discovery_server", "IPv4"},
      {"discovery_server: 1.2.3.4:0\n", "discovery_server", "1..65535"},
      {"discovery_server: 1.2.3.4:65536\n", "discovery_server", "1..65535"},
      {"discovery_server: \"1.2.3.4:\"\n", "discovery_server", "1..65535"},
      {"discovery_server: 1.2.3.4:11811:1\n", "discovery_server", "1..65535"},
      {"discovery_server: 1.2.3.4:-5\n", "discovery_server", "1..65535"},
      {"name: uav3\n", "name", "unknown key"},
      {"id: 1\nid: 2\n", "id", ""},
  };
  for (const Case& c : cases) {
    try {
      config::ParseHostConfig(c.yaml, "host.yaml");
      ADD_FAILURE() << "accepted: " << c.yaml;
    } catch (const config::ConfigError& e) {
      EXPECT_EQ(e.source(), "host.yaml") << c.yaml;
      EXPECT_EQ(e.key_path(), c.key) << c.yaml << " -> " << e.what();
      EXPECT_NE(e.reason().find(c.message), std::string::npos) << c.yaml << " -> " << e.what();
      EXPECT_GT(e.line(), 0) << c.yaml;
    }
  }
  for (const char* bad : {"- 1\n- 2\n", "just text\n", "id: [\n", "a: 1\n---\nb: 2\n"}) {
    EXPECT_THROW(config::ParseHostConfig(bad, "host.yaml"), config::ConfigError) << bad;
  }
  EXPECT_THROW(config::LoadHostConfig("/nonexistent/host.yaml"), config::ConfigError);
}

TEST(HostConfigTest, IdFromTheFileOrTheCommandLineNeverTwoDifferent) {
  config::HostConfig host;
  host.source = "host.yaml";
  AgentOptions o;
  EXPECT_THROW(ApplyHostId(host, &o), cli::UsageError);  // neither
  o.id = 2;
  ApplyHostId(host, &o);
  EXPECT_EQ(o.id, 2);  // the command line alone
  host.id = 3;
  o.id = 0;
  ApplyHostId(host, &o);
  EXPECT_EQ(o.id, 3);  // the file alone
  ApplyHostId(host, &o);
  EXPECT_EQ(o.id, 3);  // both, equal
  o.id = 2;
  try {
    ApplyHostId(host, &o);
    ADD_FAILURE() << "a conflict was accepted";
  } catch (const cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--id 2 conflicts with id: 3 in the host file host.yaml"),
              std::string::npos)
        << e.what();
  }
}

TEST(HostConfigTest, AppliesToUdpSettingsOnly) {
  const config::HostConfig host =
      config::ParseHostConfig("interface: lo\ndiscovery_server: 192.168.1.10:11900\n", "host.yaml");
  config::DdsSettings udp;
  udp.transport = config::DdsSettings::Transport::kUdp;
  config::ApplyHostConfig(host, &udp);
  EXPECT_EQ(udp.udp_interface, "lo");
  EXPECT_EQ(udp.discovery, config::DdsSettings::Discovery::kServer);
  EXPECT_EQ(udp.server_address, "192.168.1.10");
  EXPECT_EQ(udp.server_port, 11900);
  // Without a port the QoS file's stays.
  config::DdsSettings both;
  both.transport = config::DdsSettings::Transport::kBoth;
  both.server_port = 12000;
  config::ApplyHostConfig(config::ParseHostConfig("discovery_server: 10.1.2.3\n", "h"), &both);
  EXPECT_EQ(both.server_address, "10.1.2.3");
  EXPECT_EQ(both.server_port, 12000);
  EXPECT_TRUE(both.udp_interface.empty());
  // Nothing to apply them to over shared memory: refused, naming the key.
  for (const char* yaml : {"interface: lo\n", "discovery_server: 10.1.2.3\n"}) {
    config::DdsSettings shm;  // the default transport
    try {
      config::ApplyHostConfig(config::ParseHostConfig(yaml, "h"), &shm);
      ADD_FAILURE() << "applied over shm: " << yaml;
    } catch (const config::ConfigError& e) {
      EXPECT_NE(e.reason().find("transport udp or both"), std::string::npos) << e.what();
    }
  }
  // An empty file changes nothing.
  config::DdsSettings untouched;
  config::ApplyHostConfig(config::ParseHostConfig("", "h"), &untouched);
  EXPECT_EQ(untouched.discovery, config::DdsSettings::Discovery::kSimple);
  EXPECT_TRUE(untouched.udp_interface.empty());
}

TEST(HostConfigTest, InterfaceWhitelistOfARealParticipant) {
  EXPECT_EQ(dds::InterfaceIpv4Address("lo"), "127.0.0.1");
  EXPECT_EQ(dds::InterfaceIpv4Address("10.9.8.7"), "10.9.8.7");
  try {
    dds::InterfaceIpv4Address("skeinnone0");
    ADD_FAILURE() << "a missing interface was resolved";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'skeinnone0' does not exist"), std::string::npos);
  }
  // UDP on loopback only: the participant comes up; on a missing interface it refuses to.
  config::DdsSettings s;
  s.transport = config::DdsSettings::Transport::kUdp;
  s.security.enabled = false;
  s.domain_id = 229;
  s.udp_interface = "lo";
  EXPECT_NO_THROW(dds::Participant(s, "skein_host_test"));
  s.udp_interface = "skeinnone0";
  EXPECT_THROW(dds::Participant(s, "skein_host_test"), std::runtime_error);
}

TEST(AgentOptionsTest, CheckOnlyStopsBeforeDdsAndForceSkipsTheGainCheck) {
  // --check-only returns after the start-up checks (no participant: this test has no DDS), with
  // the gate's exit code for unstable gains unless --force skips the gate.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "skein_agent_check_only";
  std::filesystem::create_directories(dir);
  const std::string ring = SKEIN_CONFIG_DIR "/scale_ring_4096.yaml";
  std::ifstream in(ring);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("k2: 0.13"), 8, "k2: 3.0");
  const std::string unstable = (dir / "unstable.yaml").string();
  std::ofstream(unstable) << text;
  AgentOptions o = Parse({"--config", ring, "--id", "7", "--check-only"});
  EXPECT_TRUE(o.check_only);
  EXPECT_EQ(RunAgent(o), cli::kExitOk);
  o.config_path = unstable;
  EXPECT_EQ(RunAgent(o), cli::kExitUnstable);
  o.force = true;
  EXPECT_EQ(RunAgent(o), cli::kExitOk);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace skein::agent

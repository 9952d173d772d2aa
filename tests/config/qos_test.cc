// Tests of the DDS settings loader: the shipped QoS files carry the documented values, and every
// kind of bad input gives a ConfigError naming the source, the position, the key path and why.

#include "skein/config/qos.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>

#include <gtest/gtest.h>

#include "config_test_util.h"
#include "skein/config/load.h"

namespace skein::config {
namespace {

using R = TopicQos::Reliability;
using D = TopicQos::Durability;

using testing::kConfigDir;
constexpr char kQosSource[] = "qos.yaml";

DdsSettings LoadShippedQos(const std::string& file) {
  return LoadDdsSettings(kConfigDir + "/" + file);
}

void ExpectTopic(const TopicQos& q, R reliability, D durability, int depth,
                 const std::string& name) {
  EXPECT_EQ(q.reliability, reliability) << name;
  EXPECT_EQ(q.durability, durability) << name;
  EXPECT_FALSE(q.keep_all) << name;
  EXPECT_EQ(q.history_depth, depth) << name;
}

void ExpectSameTopic(const TopicQos& a, const TopicQos& b, const std::string& name) {
  ExpectTopic(a, b.reliability, b.durability, b.history_depth, name);
  EXPECT_EQ(a.keep_all, b.keep_all) << name;
}

// Everything but the domain, the transport and discovery is the same as in `expected`.
void ExpectSameQos(const DdsSettings& s, const DdsSettings& expected) {
  EXPECT_EQ(s.lease_duration_s, expected.lease_duration_s);
  EXPECT_EQ(s.deadline_factor, expected.deadline_factor);
  EXPECT_EQ(s.lifespan_s, expected.lifespan_s);
  EXPECT_EQ(s.profiles_file, expected.profiles_file);
  EXPECT_EQ(s.security.enabled, expected.security.enabled);
  EXPECT_EQ(s.security.pki_dir, expected.security.pki_dir);
  ExpectSameTopic(s.state, expected.state, "state");
  ExpectSameTopic(s.link_sample, expected.link_sample, "link_sample");
  ExpectSameTopic(s.link_status, expected.link_status, "link_status");
  ExpectSameTopic(s.mission, expected.mission, "mission");
  ExpectSameTopic(s.clock, expected.clock, "clock");
  ExpectSameTopic(s.netem_config, expected.netem_config, "netem_config");
}

// The domain, transport and discovery settings.
void ExpectNetwork(const DdsSettings& s, int domain_id, DdsSettings::Transport transport,
                   DdsSettings::Discovery discovery, const std::string& server = "127.0.0.1",
                   int port = 11811, int server_id = 0) {
  EXPECT_EQ(s.domain_id, domain_id);
  EXPECT_EQ(s.transport, transport);
  EXPECT_EQ(s.discovery, discovery);
  EXPECT_EQ(s.server_address, server);
  EXPECT_EQ(s.server_port, port);
  EXPECT_EQ(s.server_id, server_id);
}

// The ConfigError that `parse` throws, if any.
template <typename Parse>
std::optional<ConfigError> ErrorOf(Parse parse) {
  try {
    parse();
  } catch (const ConfigError& e) {
    return e;
  }
  return std::nullopt;
}

// Loads the file at `path` and returns the ConfigError it must throw.
ConfigError LoadError(const std::string& path) {
  const std::optional<ConfigError> e = ErrorOf([&] { LoadDdsSettings(path); });
  if (!e) ADD_FAILURE() << "expected ConfigError for " << path;
  return e.value_or(ConfigError(path, 0, 0, "", "no error"));
}

// Parses `text` and expects a ConfigError whose message matches `pattern` (ECMAScript regex).
void ExpectQosError(const std::string& text, const std::string& pattern) {
  const std::optional<ConfigError> e = ErrorOf([&] { ParseDdsSettings(text, kQosSource); });
  ASSERT_TRUE(e.has_value()) << "expected ConfigError matching /" << pattern << "/ for:\n" << text;
  EXPECT_TRUE(std::regex_search(e->what(), std::regex(pattern)))
      << "message: " << e->what() << "\npattern: " << pattern;
}

// A scratch directory for files that the loader must find (or not), removed at the end.
class QosFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("skein_qos_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const std::filesystem::path path = dir_ / name;
    std::ofstream(path) << text;
    return path.string();
  }

  std::filesystem::path dir_;
};

// ---- Shipped files -----------------------------------------------------------------------------

TEST(ShippedQos, DefaultFile) {
  const DdsSettings s = LoadShippedQos("qos.yaml");
  ExpectNetwork(s, 42, DdsSettings::Transport::kShm, DdsSettings::Discovery::kSimple);
  EXPECT_DOUBLE_EQ(s.lease_duration_s, 3.0);
  EXPECT_DOUBLE_EQ(s.deadline_factor, 3.0);
  EXPECT_LT(s.lifespan_s, 0.0);  // t_m
  EXPECT_EQ(s.profiles_file, "");
  ExpectTopic(s.state, R::kReliable, D::kVolatile, 64, "state");
  ExpectTopic(s.link_sample, R::kReliable, D::kVolatile, 256, "link_sample");
  ExpectTopic(s.link_status, R::kReliable, D::kVolatile, 64, "link_status");
  ExpectTopic(s.mission, R::kReliable, D::kTransientLocal, 1, "mission");
  ExpectTopic(s.clock, R::kReliable, D::kVolatile, 16, "clock");
  ExpectTopic(s.netem_config, R::kReliable, D::kTransientLocal, 1, "netem_config");
}

TEST(ShippedQos, DefaultFileWritesOutTheStructDefaults) {
  const DdsSettings expected;
  const DdsSettings s = LoadShippedQos("qos.yaml");
  ExpectNetwork(s, 42, expected.transport, expected.discovery, expected.server_address,
                expected.server_port, expected.server_id);
  ExpectSameQos(s, expected);
}

TEST(ShippedQos, UdpFile) {
  const DdsSettings s = LoadShippedQos("qos_udp.yaml");
  ExpectNetwork(s, 42, DdsSettings::Transport::kUdp, DdsSettings::Discovery::kSimple);
  ExpectSameQos(s, LoadShippedQos("qos.yaml"));
}

TEST(ShippedQos, DiscoveryServerFile) {
  const DdsSettings s = LoadShippedQos("qos_discovery_server.yaml");
  ExpectNetwork(s, 42, DdsSettings::Transport::kUdp, DdsSettings::Discovery::kServer, "127.0.0.1",
                11811, 0);
  ExpectSameQos(s, LoadShippedQos("qos.yaml"));
}

// DDS Security is on in every shipped file, with the PKI in its default place (so $SKEIN_PKI_DIR
// can move it).
TEST(ShippedQos, EveryFileIsSecured) {
  for (const char* file : {"qos.yaml", "qos_udp.yaml", "qos_discovery_server.yaml"}) {
    const DdsSettings s = LoadShippedQos(file);
    EXPECT_TRUE(s.security.enabled) << file;
    EXPECT_EQ(s.security.pki_dir, "") << file;
  }
  EXPECT_TRUE(DdsSettings().security.enabled);
}

// ---- Good input --------------------------------------------------------------------------------

TEST(ParseDdsSettings, SecurityOnOffAndMap) {
  EXPECT_FALSE(ParseDdsSettings("security: off\n", kQosSource).security.enabled);
  EXPECT_FALSE(ParseDdsSettings("security: false\n", kQosSource).security.enabled);
  EXPECT_TRUE(ParseDdsSettings("security: on\n", kQosSource).security.enabled);
  EXPECT_FALSE(ParseDdsSettings("security: {enabled: false}\n", kQosSource).security.enabled);
  const DdsSettings s = ParseDdsSettings("security: {pki_dir: /opt/pki}\n", kQosSource);
  EXPECT_TRUE(s.security.enabled);
  EXPECT_EQ(s.security.pki_dir, "/opt/pki");
  EXPECT_EQ(s.security.identity, "");  // not a YAML key
}

TEST(DefaultPkiDir, EnvironmentThenXdgThenHome) {
  const auto keep = [](const char* name) {
    std::optional<std::string> value;
    if (const char* v = std::getenv(name)) value = v;
    return value;
  };
  const auto pki = keep("SKEIN_PKI_DIR"), xdg = keep("XDG_DATA_HOME"), home = keep("HOME");
  setenv("SKEIN_PKI_DIR", "/a/pki", 1);
  setenv("XDG_DATA_HOME", "/xdg", 1);
  setenv("HOME", "/home/u", 1);
  EXPECT_EQ(DefaultPkiDir(), "/a/pki");
  unsetenv("SKEIN_PKI_DIR");
  EXPECT_EQ(DefaultPkiDir(), "/xdg/skein/pki");
  setenv("XDG_DATA_HOME", "", 1);
  EXPECT_EQ(DefaultPkiDir(), "/home/u/.local/share/skein/pki");
  const auto restore = [](const char* name, const std::optional<std::string>& v) {
    if (v) {
      setenv(name, v->c_str(), 1);
    } else {
      unsetenv(name);
    }
  };
  restore("SKEIN_PKI_DIR", pki);
  restore("XDG_DATA_HOME", xdg);
  restore("HOME", home);
}

TEST_F(QosFiles, PkiDirIsResolvedNextToTheQosFileAndMustNotBeAFile) {
  const std::string qos = Write("qos.yaml", "security: {enabled: true, pki_dir: keys}\n");
  EXPECT_EQ(std::filesystem::path(LoadDdsSettings(qos).security.pki_dir), dir_ / "keys");
  const std::string file = Write("not_a_dir", "x\n");
  const ConfigError e = LoadError(Write("bad.yaml", "security:\n  pki_dir: " + file + "\n"));
  EXPECT_EQ(e.key_path(), "security.pki_dir");
  EXPECT_EQ(e.line(), 2);
  EXPECT_TRUE(std::regex_search(e.reason(), std::regex("is a file, not a directory$"))) << e.what();
}

TEST(ParseDdsSettings, EmptyDocumentGivesDefaults) {
  const DdsSettings defaults;
  for (const std::string text : {"", "# only a comment\n", "{}\n"}) {
    const DdsSettings s = ParseDdsSettings(text, kQosSource);
    EXPECT_EQ(s.domain_id, defaults.domain_id) << text;
    EXPECT_EQ(s.transport, defaults.transport) << text;
    EXPECT_EQ(s.server_address, defaults.server_address) << text;
    ExpectSameQos(s, defaults);
  }
}

TEST(ParseDdsSettings, Overrides) {
  const DdsSettings s = ParseDdsSettings(R"(domain_id: 230
transport: both
discovery: {mode: server, server: 10.0.12.255, port: 65535, server_id: 255}
lease_duration: 0.5
deadline_factor: 1.5
lifespan: 0.25
topics:
  state: {reliability: best_effort, history: keep_all}
  link_sample: {history: 1}
  clock: {durability: transient_local}
  mission: {history: keep_all}
)",
                                         kQosSource);
  EXPECT_EQ(s.domain_id, 230);
  EXPECT_EQ(s.transport, DdsSettings::Transport::kBoth);
  EXPECT_EQ(s.discovery, DdsSettings::Discovery::kServer);
  EXPECT_EQ(s.server_address, "10.0.12.255");
  EXPECT_EQ(s.server_port, 65535);
  EXPECT_EQ(s.server_id, 255);
  EXPECT_DOUBLE_EQ(s.lease_duration_s, 0.5);
  EXPECT_DOUBLE_EQ(s.deadline_factor, 1.5);
  EXPECT_DOUBLE_EQ(s.lifespan_s, 0.25);
  EXPECT_EQ(s.state.reliability, R::kBestEffort);
  EXPECT_EQ(s.state.durability, D::kVolatile);  // untouched keys keep the topic's default
  EXPECT_TRUE(s.state.keep_all);
  ExpectTopic(s.link_sample, R::kReliable, D::kVolatile, 1, "link_sample");
  ExpectTopic(s.clock, R::kReliable, D::kTransientLocal, 16, "clock");
  EXPECT_TRUE(s.mission.keep_all);
  EXPECT_EQ(s.mission.durability, D::kTransientLocal);
  ExpectTopic(s.netem_config, R::kReliable, D::kTransientLocal, 1, "netem_config");
}

TEST(ParseDdsSettings, XmlTransportAndExplicitMission) {
  const DdsSettings s = ParseDdsSettings(
      "transport: xml\ntopics:\n  mission: {reliability: reliable, durability: transient_local}\n",
      kQosSource);
  EXPECT_EQ(s.transport, DdsSettings::Transport::kXml);
  ExpectTopic(s.mission, R::kReliable, D::kTransientLocal, 1, "mission");
}

TEST_F(QosFiles, ProfilesFileIsResolvedNextToTheQosFile) {
  const std::string xml = Write("profiles.xml", "<profiles/>\n");
  const std::string qos = Write("qos.yaml", "profiles_file: profiles.xml\n");
  EXPECT_EQ(std::filesystem::path(LoadDdsSettings(qos).profiles_file), std::filesystem::path(xml));
  // An absolute path is kept as it is.
  const std::string absolute = Write("abs.yaml", "profiles_file: " + xml + "\n");
  EXPECT_EQ(LoadDdsSettings(absolute).profiles_file, xml);
}

// ---- Bad input ---------------------------------------------------------------------------------

TEST(BadQos, UnknownKey) {
  ExpectQosError("domain_id: 1\ndomian: 2\n",
                 R"(^qos\.yaml:2:1: domian: unknown key 'domian' \(allowed: domain_id, transport, )"
                 R"(discovery, .*topics\)$)");
  ExpectQosError("discovery: {mode: simple, address: 1.2.3.4}\n",
                 R"(^qos\.yaml:1:27: discovery\.address: unknown key 'address' \(allowed: mode, )"
                 R"(server, port, server_id\)$)");
  ExpectQosError("topics:\n  state: {depth: 3}\n",
                 R"(^qos\.yaml:2:11: topics\.state\.depth: unknown key 'depth' \(allowed: )"
                 R"(reliability, durability, history\)$)");
  ExpectQosError("topics:\n  status: {}\n",
                 R"(^qos\.yaml:2:3: topics\.status: unknown key 'status' \(allowed: state, )"
                 R"(link_sample, link_status, mission, clock, netem_config\)$)");
}

TEST(BadQos, BadSecurity) {
  ExpectQosError("security: {enable: true}\n",
                 R"(^qos\.yaml:1:12: security\.enable: unknown key 'enable' \(allowed: enabled, )"
                 R"(pki_dir\)$)");
  ExpectQosError("security: maybe\n", R"(^qos\.yaml:1:11: security: expected true or false, )");
  ExpectQosError("security: [on]\n",
                 R"(^qos\.yaml:1:11: security: expected on, off or a map \{enabled, pki_dir\}, )");
  ExpectQosError("security: {enabled: 1}\n",
                 R"(^qos\.yaml:1:21: security\.enabled: expected true )");
}

TEST(BadQos, DuplicateKey) {
  ExpectQosError("transport: shm\ntransport: udp\n",
                 R"(^qos\.yaml:2:1: transport: duplicate key 'transport'$)");
}

TEST(BadQos, WrongType) {
  ExpectQosError(
      "domain_id: \"42\"\n",
      R"(^qos\.yaml:1:12: domain_id: expected an integer, found the quoted string "42"$)");
  ExpectQosError("domain_id: 4.2\n",
                 R"(^qos\.yaml:1:12: domain_id: expected an integer, found '4\.2'$)");
  ExpectQosError("lease_duration: [3]\n",
                 R"(^qos\.yaml:1:17: lease_duration: expected a number, found a sequence of 1 )"
                 R"(item\(s\)$)");
  ExpectQosError("deadline_factor: .inf\n",
                 R"(^qos\.yaml:1:18: deadline_factor: expected a finite number, found '\.inf'$)");
  ExpectQosError("discovery: simple\n",
                 R"(^qos\.yaml:1:12: discovery: expected a map, found 'simple'$)");
  ExpectQosError("topics:\n  clock:\n",
                 R"(^qos\.yaml:2:3: topics\.clock: expected a map, found null$)");
  ExpectQosError("[1, 2]\n", R"(^qos\.yaml:1:1: the document must be a map of DDS settings, )"
                             R"(found a sequence of 2 item\(s\)$)");
}

TEST(BadQos, DomainOutOfRange) {
  ExpectQosError("domain_id: 231\n",
                 R"(^qos\.yaml:1:12: domain_id: a DDS domain id must be in 0\.\.230, got 231$)");
  ExpectQosError("domain_id: -1\n",
                 R"(^qos\.yaml:1:12: domain_id: a DDS domain id must be in 0\.\.230, got -1$)");
}

TEST(BadQos, BadTransportName) {
  ExpectQosError(
      "transport: tcp\n",
      R"(^qos\.yaml:1:12: transport: unknown transport 'tcp' \(allowed: shm, udp, both, )"
      R"(xml\)$)");
  ExpectQosError("transport: \"udp\"\n",
                 R"(^qos\.yaml:1:12: transport: expected one of shm, udp, both, xml, found the )"
                 R"(quoted string "udp"$)");
  ExpectQosError("discovery: {mode: multicast}\n",
                 R"(^qos\.yaml:1:19: discovery\.mode: unknown discovery mode 'multicast' )"
                 R"(\(allowed: simple, server\)$)");
}

TEST(BadQos, BadServerAddress) {
  for (const std::string bad : {"localhost", "256.0.0.1", "1.2.3", "1.2.3.4.5", "01.2.3.4",
                                "1..2.3", "1.2.3.4 ", "1.2.3.-4", "1.2.3.1000", "::1"}) {
    ExpectQosError("discovery:\n  server: '" + bad + "'\n",
                   R"(^qos\.yaml:2:11: discovery\.server: expected an IPv4 address a\.b\.c\.d .*, )"
                   R"(found the quoted string ")" +
                       std::regex_replace(bad, std::regex(R"([.])"), R"(\.)") + "\"$");
  }
  ExpectQosError("discovery: {server: 192.168.1}\n",
                 R"(^qos\.yaml:1:21: discovery\.server: expected an IPv4 address a\.b\.c\.d )"
                 R"(\(four numbers 0\.\.255, no leading zeros\), found '192\.168\.1'$)");
  EXPECT_EQ(ParseDdsSettings("discovery: {server: 0.0.0.0}\n", kQosSource).server_address,
            "0.0.0.0");
}

TEST(BadQos, PortOutOfRange) {
  ExpectQosError("discovery:\n  port: 0\n",
                 R"(^qos\.yaml:2:9: discovery\.port: a UDP port must be in 1\.\.65535, got 0$)");
  ExpectQosError(
      "discovery:\n  port: 65536\n",
      R"(^qos\.yaml:2:9: discovery\.port: a UDP port must be in 1\.\.65535, got 65536$)");
  ExpectQosError("discovery:\n  server_id: 256\n",
                 R"(^qos\.yaml:2:14: discovery\.server_id: a discovery server id .* must be in )"
                 R"(0\.\.255, got 256$)");
}

TEST(BadQos, MissionNotTransientLocal) {
  ExpectQosError("topics:\n  mission: {reliability: reliable, durability: volatile}\n",
                 R"(^qos\.yaml:2:48: topics\.mission\.durability: the mission topic must be )"
                 R"(transient_local, not volatile: agents that join late must still get the )"
                 R"(mission)");
  // The other topics may be volatile.
  EXPECT_NO_THROW(
      ParseDdsSettings("topics:\n  netem_config: {durability: volatile}\n", kQosSource));
}

TEST(BadQos, MissionBestEffort) {
  ExpectQosError("topics:\n  mission:\n    reliability: best_effort\n",
                 R"(^qos\.yaml:3:18: topics\.mission\.reliability: the mission topic must be )"
                 R"(reliable, not best_effort: .*late joiners.* must get the mission$)");
}

TEST(BadQos, HistoryZero) {
  ExpectQosError("topics:\n  state: {history: 0}\n",
                 R"(^qos\.yaml:2:20: topics\.state\.history: a KEEP_LAST history depth must be )"
                 R"(>= 1 \(or keep_all\), got 0$)");
  ExpectQosError("topics:\n  clock: {history: keep_last}\n",
                 R"(^qos\.yaml:2:20: topics\.clock\.history: expected keep_all or an integer )"
                 R"(depth >= 1, found 'keep_last'$)");
  ExpectQosError("topics:\n  clock: {history: 4294967296}\n",
                 R"(^qos\.yaml:2:20: topics\.clock\.history: a KEEP_LAST history depth must be )"
                 R"(<= 2147483647, got 4294967296$)");
}

TEST(BadQos, NegativeLifespan) {
  ExpectQosError("lifespan: -0.5\n",
                 R"(^qos\.yaml:1:11: lifespan: must be > 0 seconds, or t_m for the swarm's delay )"
                 R"(bound, got -0\.5$)");
  ExpectQosError("lifespan: 0\n", R"(^qos\.yaml:1:11: lifespan: must be > 0 seconds.*, got 0$)");
  ExpectQosError(
      "lifespan: tm\n",
      R"(^qos\.yaml:1:11: lifespan: expected t_m or a number of seconds > 0, found 'tm'$)");
  ExpectQosError("lease_duration: 0\n", R"(^qos\.yaml:1:17: lease_duration: must be > 0, got 0$)");
}

TEST(BadQos, MissingProfilesFile) {
  ExpectQosError("transport: xml\nprofiles_file: /nonexistent/skein_profiles.xml\n",
                 R"(^qos\.yaml:2:16: profiles_file: the Fast DDS XML profiles file )"
                 R"('/nonexistent/skein_profiles\.xml' does not exist$)");
}

TEST_F(QosFiles, MissingProfilesFileNamesTheResolvedPath) {
  const ConfigError e = LoadError(Write("qos.yaml", "domain_id: 1\nprofiles_file: missing.xml\n"));
  EXPECT_EQ(e.source(), (dir_ / "qos.yaml").string());
  EXPECT_EQ(e.line(), 2);
  EXPECT_EQ(e.column(), 16);
  EXPECT_EQ(e.key_path(), "profiles_file");
  EXPECT_EQ(e.reason(), "the Fast DDS XML profiles file 'missing.xml' (" +
                            (dir_ / "missing.xml").string() + ") does not exist");
  const ConfigError d = LoadError(Write("dir.yaml", "profiles_file: " + dir_.string() + "\n"));
  EXPECT_EQ(d.key_path(), "profiles_file");
  EXPECT_TRUE(std::regex_search(d.reason(), std::regex("is a directory$"))) << d.what();
}

TEST(BadQos, YamlSyntaxError) {
  ExpectQosError("domain_id: 42\ntopics:\n  state: {reliability: reliable\n",
                 R"(^qos\.yaml:4:1: YAML syntax error: end of map flow not found$)");
  ExpectQosError("domain_id: 42\ntransport: shm\n  discovery: {}\n",
                 R"(^qos\.yaml:3:[0-9]+: YAML syntax error: .+)");
}

TEST(BadQos, MissingQosFile) {
  const std::string path = kConfigDir + "/does_not_exist_qos.yaml";
  EXPECT_EQ(std::string(LoadError(path).what()), path + ": cannot open QoS file: no such file");
  EXPECT_EQ(std::string(LoadError(kConfigDir).what()),
            kConfigDir + ": cannot read QoS file: it is a directory");
}

}  // namespace
}  // namespace skein::config

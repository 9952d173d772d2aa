// The shared command line: exit codes of RunMain, the shared options' checks, and where the DDS
// settings come from.
#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

#include "skein/cli/app.h"
#include "skein/cli/log.h"
#include "skein/config/load.h"

namespace skein::cli {
namespace {

// Runs `body` through RunMain with the given arguments (argv[0] added).
int RunWith(CLI::App& app, std::vector<std::string> args, const std::function<int()>& body) {
  args.insert(args.begin(), app.get_name());
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return RunMain(app, static_cast<int>(argv.size()), argv.data(), body);
}

TEST(RunMainTest, ExitCodes) {
  const auto ok = [] { return 7; };
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {}, ok), 7);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {"--help"}, ok), kExitOk);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {"--no-such-option"}, ok), kExitUsage);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {"--log-level", "loud"}, ok), kExitUsage);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {}, []() -> int { throw UsageError("no"); }), kExitUsage);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(
        RunWith(app, {}, []() -> int { throw config::ConfigError("f.yaml", 1, 2, "a.b", "bad"); }),
        kExitUsage);
  }
  {
    CLI::App app{"t", "skein-test"};
    EXPECT_EQ(RunWith(app, {}, []() -> int { throw std::runtime_error("boom"); }), kExitFailure);
  }
}

TEST(RunMainTest, LogLevelIsApplied) {
  CLI::App app{"t", "skein-test"};
  LogLevel seen = LogLevel::info;
  EXPECT_EQ(RunWith(app, {"--log-level", "error"},
                    [&] {
                      seen = spdlog::default_logger()->level();
                      return 0;
                    }),
            0);
  EXPECT_EQ(seen, LogLevel::err);
}

TEST(SharedOptionsTest, ModeAcceptsOnlyTheTwoModes) {
  for (const auto& [arg, want] :
       std::vector<std::pair<std::string, int>>{{"lockstep", 0}, {"realtime", 1}, {"fast", -1}}) {
    CLI::App app{"t", "skein-test"};
    RunMode mode = RunMode::kLockstep;
    AddModeOption(app, &mode);
    const int rc = RunWith(app, {"--mode", arg}, [] { return 0; });
    if (want < 0) {
      EXPECT_EQ(rc, kExitUsage) << arg;
    } else {
      EXPECT_EQ(rc, 0) << arg;
      EXPECT_EQ(mode, want == 1 ? RunMode::kRealtime : RunMode::kLockstep) << arg;
    }
  }
}

TEST(SharedOptionsTest, DomainAndPriorityRanges) {
  for (const auto& [args, rc] : std::vector<std::pair<std::vector<std::string>, int>>{
           {{"--domain", "0"}, 0},
           {{"--domain", std::to_string(config::kMaxDomainId)}, 0},
           {{"--domain", std::to_string(config::kMaxDomainId + 1)}, kExitUsage},
           {{"--domain", "-1"}, kExitUsage},
           {{"--domain", "x"}, kExitUsage},
           {{"--rt-priority", "99"}, 0},
           {{"--rt-priority", "100"}, kExitUsage}}) {
    CLI::App app{"t", "skein-test"};
    DdsOptions dds;
    int priority = 0;
    AddDdsOptions(app, &dds);
    AddRtPriorityOption(app, &priority, "loop");
    EXPECT_EQ(RunWith(app, args, [] { return 0; }), rc) << args[0] << " " << args[1];
  }
}

TEST(LoadDdsTest, QosFileThenEnvironmentThenBuiltIn) {
  const std::string qos = std::string(SKEIN_CONFIG_DIR) + "/qos.yaml";
  const std::string udp = std::string(SKEIN_CONFIG_DIR) + "/qos_udp.yaml";
  ::unsetenv("SKEIN_QOS");
  const LoadedDds builtin = LoadDds({});
  EXPECT_EQ(builtin.source, "built-in defaults");
  EXPECT_EQ(builtin.settings.domain_id, config::DdsSettings{}.domain_id);

  ::setenv("SKEIN_QOS", udp.c_str(), 1);
  EXPECT_EQ(LoadDds({}).source, udp);
  const LoadedDds from_flag = LoadDds({qos, std::nullopt});
  EXPECT_EQ(from_flag.source, qos);
  EXPECT_EQ(from_flag.settings.domain_id, config::LoadDdsSettings(qos).domain_id);
  EXPECT_EQ(LoadDds({qos, 7}).settings.domain_id, 7);
  ::unsetenv("SKEIN_QOS");
}

}  // namespace
}  // namespace skein::cli

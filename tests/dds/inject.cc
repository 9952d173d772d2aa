// skein_inject: a hostile or broken peer for tests. Publishes crafted AgentState samples on the
// state topic: spoofed (claims another agent's id), non-finite, from the future, unknown id.

#include <cmath>
#include <iostream>
#include <limits>

#include "skein/cli/args.h"
#include "skein/cli/common_options.h"
#include "skein/cli/process.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace cli = skein::cli;
namespace config = skein::config;
namespace core = skein::core;
namespace sdds = skein::dds;
namespace msg = skein::msg;

int main(int argc, char** argv) {
  try {
    auto options = cli::CommonDdsOptions();
    options.insert(options.end(), {{"kind", "spoofed | nan | future | unknown | all", true, "all"},
                                   {"name", "participant name to use", true, "skein_inject"},
                                   {"claim", "agent id the samples claim to be", true, "2"},
                                   {"duration", "seconds to keep publishing", true, "10"},
                                   {"rate", "samples per second per kind", true, "20"}});
    const cli::Args args(argc, argv, "skein_inject", "Publishes bad samples (test tool).", options);
    if (args.help_requested()) {
      std::cout << args.Usage();
      return 0;
    }
    cli::InstallStopHandlers();
    const config::DdsSettings settings = cli::LoadDdsFromArgs(args);
    sdds::Participant participant(settings, args.GetOr("name", "skein_inject"));
    sdds::Writer<msg::AgentStatePubSubType, msg::AgentState> out(
        participant, sdds::kStateTopic,
        sdds::MakeWriterQos(settings, sdds::TopicKind::kState, {0.2, 0.4, false}));
    const std::string kind = args.GetOr("kind", "all");
    const auto claim = static_cast<std::uint32_t>(args.GetInt("claim", 2));
    const double duration = args.GetDouble("duration", 10);
    const double rate = args.GetDouble("rate", 20);
    const auto end = cli::NowMonotonicNs() + static_cast<std::int64_t>(duration * 1e9);
    std::int64_t step = 0;
    std::uint64_t sent = 0;
    while (!cli::StopRequested() && cli::NowMonotonicNs() < end) {
      auto make = [&](std::uint32_t id, std::int64_t s) {
        msg::AgentState m =
            sdds::ToMsg(static_cast<int>(id) - 1, s, core::AgentState{{100, 100, 100}, {0, 0, 0}});
        m.source_time_ns(cli::NowRealtimeNs());
        return m;
      };
      if (kind == "spoofed" || kind == "all") {
        out.Write(make(claim, step));
        ++sent;
      }
      if (kind == "nan" || kind == "all") {
        msg::AgentState m = make(claim, step);
        m.pos().x(std::numeric_limits<double>::quiet_NaN());
        out.Write(m);
        ++sent;
      }
      if (kind == "future" || kind == "all") {
        out.Write(make(claim, step + 1000000));
        ++sent;
      }
      if (kind == "unknown" || kind == "all") {
        out.Write(make(999, step));
        ++sent;
      }
      ++step;
      cli::SleepUntilMonotonic(cli::NowMonotonicNs() + static_cast<std::int64_t>(1e9 / rate));
    }
    cli::Log("inject", "sent " + std::to_string(sent) + " bad samples");
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "skein_inject: " << e.what() << '\n';
    return 1;
  }
}

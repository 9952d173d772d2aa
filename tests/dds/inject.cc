// skein-inject: a hostile or broken peer for the DDS tests. Publishes crafted AgentState samples
// on the state topic under a participant name of its choosing: spoofed (claims another agent's
// id), non-finite, from the future, unknown id.

#include <limits>
#include <string>

#include "skein/cli/app.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace {

struct InjectOptions {
  skein::cli::DdsOptions dds;
  std::string kind = "all";
  std::string name = "skein_inject";
  int claim = 2;
  double duration_s = 10.0;
  double rate_hz = 20.0;
};

int Inject(const InjectOptions& o) {
  namespace cli = skein::cli;
  namespace sdds = skein::dds;
  cli::InstallStopHandlers();
  const cli::LoadedDds dds = cli::LoadDds(o.dds);
  sdds::Participant participant(dds.settings, o.name);
  sdds::Writer<skein::msg::AgentStatePubSubType, skein::msg::AgentState> out(
      participant, sdds::kStateTopic,
      sdds::MakeWriterQos(dds.settings, sdds::TopicKind::kState, {0.2, 0.4, false}));
  const auto make = [](int id, std::int64_t step) {
    sdds::StateReport r;
    r.agent_id = id;
    r.step = step;
    r.state = {{100, 100, 100}, {0, 0, 0}};
    r.source_time_ns = cli::NowRealtimeNs();
    return r;
  };
  const std::int64_t end = cli::NowMonotonicNs() + cli::SecondsToNs(o.duration_s);
  std::uint64_t sent = 0;
  for (std::int64_t step = 0; !cli::StopRequested() && cli::NowMonotonicNs() < end; ++step) {
    const bool all = o.kind == "all";
    std::vector<sdds::StateReport> bad;
    if (all || o.kind == "spoofed") bad.push_back(make(o.claim, step));
    if (all || o.kind == "nan") {
      bad.push_back(make(o.claim, step));
      bad.back().state.pos[0] = std::numeric_limits<double>::quiet_NaN();
    }
    if (all || o.kind == "future") bad.push_back(make(o.claim, step + 1000000));
    if (all || o.kind == "unknown") bad.push_back(make(999, step));
    for (const auto& r : bad) sent += out.Write(sdds::ToMsg(r)) ? 1 : 0;
    cli::SleepForSeconds(1.0 / o.rate_hz);
  }
  spdlog::info("sent {} bad samples", sent);
  return cli::kExitOk;
}

void AddInjectOptions(CLI::App& app, InjectOptions* o) {
  skein::cli::AddDdsOptions(app, &o->dds);
  app.add_option("--kind", o->kind, "what to send")
      ->check(CLI::IsMember({"spoofed", "nan", "future", "unknown", "all"}))
      ->capture_default_str();
  app.add_option("--name", o->name, "participant name to use")->capture_default_str();
  app.add_option("--claim", o->claim, "agent id the samples claim to be")->capture_default_str();
  app.add_option("--duration", o->duration_s, "seconds to keep publishing")
      ->capture_default_str()
      ->check(skein::cli::Positive());
  app.add_option("--rate", o->rate_hz, "rounds of samples per second")
      ->capture_default_str()
      ->check(skein::cli::Positive());
}

}  // namespace

int main(int argc, char** argv) {
  return skein::cli::RunMain<InjectOptions>(
      argc, argv, "skein-inject", "Publishes bad agent states (a hostile peer for tests).",
      AddInjectOptions, Inject);
}

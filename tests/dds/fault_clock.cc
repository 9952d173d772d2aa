// skein-fault-clock: a forged lockstep clock for the fault tests. Publishes ClockTicks carrying an
// abort_reason on skein/clock under a participant name of its choosing (skein_netem, to stand in
// for a netem that aborts the mission), until its duration has passed.

#include <string>

#include "skein/cli/app.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace {

struct FaultClockOptions {
  skein::cli::DdsOptions dds;
  std::string name = skein::dds::kNetemParticipantName;
  std::string reason = "agent 3 is gone (test)";
  std::int64_t step = 0;
  double duration_s = 5.0;
  double rate_hz = 10.0;
};

int Run(const FaultClockOptions& o) {
  namespace cli = skein::cli;
  namespace sdds = skein::dds;
  cli::InstallStopHandlers();
  const cli::LoadedDds dds = cli::LoadDds(o.dds);
  sdds::Participant participant(dds.settings, o.name);
  sdds::Writer<skein::msg::ClockTickPubSubType, skein::msg::ClockTick> out(
      participant, sdds::kClockTopic,
      sdds::MakeWriterQos(dds.settings, sdds::TopicKind::kClock, {0.2, 0.4, false}));
  sdds::ClockTickReport tick;
  tick.step = o.step;
  tick.abort_reason = o.reason;
  const skein::msg::ClockTick msg = sdds::ToMsg(tick);
  const std::int64_t end = cli::NowMonotonicNs() + cli::SecondsToNs(o.duration_s);
  std::uint64_t sent = 0;
  while (!cli::StopRequested() && cli::NowMonotonicNs() < end) {
    sent += out.Write(msg) ? 1 : 0;
    cli::SleepForSeconds(1.0 / o.rate_hz);
  }
  spdlog::info("sent {} abort ticks ({} readers matched)", sent, out.matched());
  return cli::kExitOk;
}

void AddOptions(CLI::App& app, FaultClockOptions* o) {
  skein::cli::AddDdsOptions(app, &o->dds);
  app.add_option("--name", o->name, "participant name to use")->capture_default_str();
  app.add_option("--reason", o->reason, "the abort_reason")->capture_default_str();
  app.add_option("--step", o->step, "the step the ticks announce")->capture_default_str();
  app.add_option("--duration", o->duration_s, "seconds to keep publishing")
      ->capture_default_str()
      ->check(skein::cli::Positive());
  app.add_option("--rate", o->rate_hz, "ticks per second")
      ->capture_default_str()
      ->check(skein::cli::Positive());
}

}  // namespace

int main(int argc, char** argv) {
  return skein::cli::RunMain<FaultClockOptions>(
      argc, argv, "skein-fault-clock", "Publishes lockstep clock ticks that abort the mission.",
      AddOptions, Run);
}

// skein-inject: a hostile or broken peer for the DDS tests. Publishes crafted AgentState samples
// on an agent's state topic (the claimed agent's, or --topic-of's) under a participant name of its
// choosing: spoofed (claims another agent's id), non-finite, from the future, unknown id. With DDS
// Security it presents the certificate of a chosen identity (--identity), or none (--identity none:
// an unauthenticated participant), and can put its writer in another identity's partition
// (--partition, which the local access control refuses) or move it there after creation
// (--repartition), as a middleware patched to skip its local access checks would. `--kind listen`
// writes nothing and counts what it can read on every skein topic.

#include <atomic>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include <fastdds/dds/publisher/qos/PublisherQos.hpp>
#include <nlohmann/json.hpp>

#include "skein/cli/app.h"
#include "skein/cli/clock.h"
#include "skein/cli/log.h"
#include "skein/cli/run_output.h"
#include "skein/cli/stop.h"
#include "skein/dds/convert.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/state_readers.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace {

namespace cli = skein::cli;
namespace sdds = skein::dds;

struct InjectOptions {
  skein::cli::DdsOptions dds;
  std::string kind = "all";
  std::string name = "skein_inject";
  std::string identity;  // "": the name's; "none": no credentials (security off for this peer)
  std::string partition;
  std::string repartition;
  int claim = 2;
  std::optional<int> topic_of;  // the agent whose state topic to write on (default: claim)
  int listen_agents = 16;
  double duration_s = 10.0;
  double rate_hz = 20.0;
  std::string report_path;
};

// Every topic this peer can try to read, with what it has taken.
struct Listeners {
  Listeners(sdds::Participant& p, const skein::config::DdsSettings& s, int agents) {
    const sdds::QosTiming t{0.2, 0.4, false};
    using sdds::TopicKind;
    state.emplace(p, sdds::AllAgentIds(agents), sdds::MakeRecorderQos(s, TopicKind::kState, t));
    sample.emplace(p, sdds::kLinkSampleTopic, sdds::MakeRecorderQos(s, TopicKind::kLinkSample, t));
    status.emplace(p, sdds::kLinkStatusTopic, sdds::MakeRecorderQos(s, TopicKind::kLinkStatus, t));
    mission.emplace(p, sdds::kMissionTopic, sdds::MakeRecorderQos(s, TopicKind::kMission, t));
    clock.emplace(p, sdds::kClockTopic, sdds::MakeRecorderQos(s, TopicKind::kClock, t));
    config.emplace(p, sdds::kNetemConfigTopic,
                   sdds::MakeRecorderQos(s, TopicKind::kNetemConfig, t));
  }
  void Poll() {
    const auto count = [this](const char* topic) {
      return [topic, tally = &counts_, by = &by_writer_](const auto& r) {
        ++(*tally)[topic];
        ++(*by)[std::string(topic) + " <- " + std::string(r.writer)];
      };
    };
    state->TakeEach(count(kStatesLabel));
    sample->TakeEach(count(sdds::kLinkSampleTopic));
    status->TakeEach(count(sdds::kLinkStatusTopic));
    mission->TakeEach(count(sdds::kMissionTopic));
    clock->TakeEach(count(sdds::kClockTopic));
    config->TakeEach(count(sdds::kNetemConfigTopic));
  }
  const std::map<std::string, std::uint64_t>& counts() const { return counts_; }
  /// "topic <- writer identity": the same counts by who wrote them.
  const std::map<std::string, std::uint64_t>& by_writer() const { return by_writer_; }

  // Every agent's state topic, counted together as "skein/state".
  static constexpr const char* kStatesLabel = "skein/state";
  std::optional<sdds::StateReaders> state;
  std::optional<sdds::Reader<skein::msg::LinkSamplePubSubType, skein::msg::LinkSample>> sample;
  std::optional<sdds::Reader<skein::msg::LinkStatusPubSubType, skein::msg::LinkStatus>> status;
  std::optional<sdds::Reader<skein::msg::MissionPubSubType, skein::msg::Mission>> mission;
  std::optional<sdds::Reader<skein::msg::ClockTickPubSubType, skein::msg::ClockTick>> clock;
  std::optional<sdds::Reader<skein::msg::NetemConfigPubSubType, skein::msg::NetemConfig>> config;

 private:
  std::map<std::string, std::uint64_t> counts_;
  std::map<std::string, std::uint64_t> by_writer_;
};

// Moves every writer of the participant's publisher to `partition`. Fast DDS checks a writer's
// partition against the local permissions only when the writer is created, so this is how a peer
// holding one identity's certificate tries to speak in another identity's partition.
void Repartition(sdds::Participant& participant, const std::string& partition) {
  eprosima::fastdds::dds::PublisherQos qos = participant.publisher()->get_qos();
  qos.partition().clear();
  qos.partition().push_back(partition.c_str());
  if (participant.publisher()->set_qos(qos) !=
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    throw std::runtime_error("cannot move the publisher to partition " + partition);
  }
  spdlog::info("publisher moved to partition {}", partition);
}

int Inject(const InjectOptions& o) {
  cli::InstallStopHandlers();
  cli::LoadedDds dds = cli::LoadDds(o.dds);
  if (o.identity == "none") {
    dds.settings.security.enabled = false;
  } else {
    dds.settings.security.identity = o.identity;
  }
  sdds::Participant participant(dds.settings, o.name);
  nlohmann::json report = {{"name", o.name},
                           {"identity", o.identity == "none" ? "" : participant.identity()},
                           {"secured", dds.settings.security.enabled}};
  const std::int64_t end = cli::NowMonotonicNs() + cli::SecondsToNs(o.duration_s);
  if (o.kind == "listen") {
    Listeners in(participant, dds.settings, o.listen_agents);
    while (!cli::StopRequested() && cli::NowMonotonicNs() < end) {
      in.Poll();
      cli::SleepForSeconds(0.05);
    }
    in.Poll();
    report["received"] = in.counts();
    report["received_by_writer"] = in.by_writer();
    std::uint64_t total = 0;
    for (const auto& [topic, n] : in.counts()) total += n;
    spdlog::info("received {} samples", total);
    if (!o.report_path.empty()) cli::WriteJsonFile(o.report_path, report);
    return cli::kExitOk;
  }
  if (!o.partition.empty()) Repartition(participant, o.partition);
  sdds::Writer<skein::msg::AgentStatePubSubType, skein::msg::AgentState> out(
      participant, sdds::StateTopic(o.topic_of.value_or(o.claim)),
      sdds::MakeWriterQos(dds.settings, sdds::TopicKind::kState, {0.2, 0.4, false}));
  if (!o.repartition.empty()) Repartition(participant, o.repartition);
  const auto make = [](int id, std::int64_t step) {
    sdds::StateReport r;
    r.agent_id = id;
    r.step = step;
    r.state = {{100, 100, 100}, {0, 0, 0}};
    r.source_time_ns = cli::NowRealtimeNs();
    return r;
  };
  std::uint64_t sent = 0;
  int matched_max = 0;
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
    matched_max = std::max(matched_max, out.matched());
    cli::SleepForSeconds(1.0 / o.rate_hz);
  }
  spdlog::info("sent {} bad samples; at most {} readers matched", sent, matched_max);
  report["sent"] = sent;
  report["matched_max"] = matched_max;
  if (!o.report_path.empty()) cli::WriteJsonFile(o.report_path, report);
  return cli::kExitOk;
}

void AddInjectOptions(CLI::App& app, InjectOptions* o) {
  skein::cli::AddDdsOptions(app, &o->dds);
  app.add_option("--kind", o->kind, "what to send (listen: send nothing, count what is readable)")
      ->check(CLI::IsMember({"spoofed", "nan", "future", "unknown", "all", "listen"}))
      ->capture_default_str();
  app.add_option("--name", o->name, "participant name to use")->capture_default_str();
  app.add_option("--identity", o->identity,
                 "DDS Security identity whose certificate to present (default: the name's); "
                 "none: no credentials at all");
  app.add_option("--partition", o->partition,
                 "put the writer in this partition from the start (local access control decides)");
  app.add_option("--repartition", o->repartition,
                 "after creating the writer, move it to this partition (another identity's)");
  app.add_option("--claim", o->claim, "agent id the samples claim to be")->capture_default_str();
  app.add_option("--topic-of", o->topic_of,
                 "write on this agent's state topic (default: the claimed agent's)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--listen-agents", o->listen_agents, "--kind listen: read agents 1..N's states")
      ->capture_default_str()
      ->check(CLI::Range(1, 8192));
  app.add_option("--duration", o->duration_s, "seconds to keep publishing")
      ->capture_default_str()
      ->check(skein::cli::Positive());
  app.add_option("--rate", o->rate_hz, "rounds of samples per second")
      ->capture_default_str()
      ->check(skein::cli::Positive());
  app.add_option("--report", o->report_path,
                 "write a JSON report: samples sent and readers matched, or samples received");
}

}  // namespace

int main(int argc, char** argv) {
  return skein::cli::RunMain<InjectOptions>(
      argc, argv, "skein-inject", "Publishes bad agent states (a hostile peer for tests).",
      AddInjectOptions, Inject);
}

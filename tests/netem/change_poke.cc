// skein-change-poke: a test tool that publishes one raw NetemChange on skein/netem_change under any
// participant name, with no validation (what a hostile or buggy participant can send), and prints
// netem's answer on skein/netem_config as one line: "answer revision R applied A step S: REASON",
// or "no answer". Exit 0 once answered, 1 if not, 2 for a bad command line.
//   skein-change-poke --qos Q --domain D --as NAME [--revision R] [--p X] [--t-m X] [--tau-max N]
//                     [--links 1,2,2,3] [--apply-at S] [--timeout S]
#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "skein/cli/app.h"
#include "skein/cli/clock.h"
#include "skein/dds/endpoint.h"
#include "skein/dds/participant.h"
#include "skein/dds/topics.h"
#include "skeinPubSubTypes.h"

namespace {

struct PokeOptions {
  skein::cli::DdsOptions dds;
  std::string as = "skein_netem_ctl";
  std::uint32_t revision = 4242;
  double p = -1, t_m = -1;
  int tau_max = -1;
  std::string links;
  std::int64_t apply_at = 0;
  double timeout_s = 20.0;
};

int Poke(const PokeOptions& o) {
  namespace dds = skein::dds;
  namespace cli = skein::cli;
  const cli::LoadedDds loaded = cli::LoadDds(o.dds);
  dds::Participant participant(loaded.settings, o.as);
  dds::Writer<skein::msg::NetemChangePubSubType, skein::msg::NetemChange> out(
      participant, dds::kNetemChangeTopic,
      dds::MakeWriterQos(loaded.settings, dds::TopicKind::kNetemChange, {}));
  dds::Reader<skein::msg::NetemConfigPubSubType, skein::msg::NetemConfig> in(
      participant, dds::kNetemConfigTopic,
      dds::MakeReaderQos(loaded.settings, dds::TopicKind::kNetemConfig, {}));
  const std::int64_t deadline = cli::NowMonotonicNs() + cli::SecondsToNs(o.timeout_s);
  if (!cli::PollUntil([&] { return out.matched() > 0 && in.matched() > 0; }, deadline)) {
    std::printf("no netem\n");
    return 1;
  }
  skein::msg::NetemChange m;
  m.revision(o.revision);
  m.p(o.p);
  m.t_m_s(o.t_m);
  m.tau_max_steps(o.tau_max);
  std::stringstream ids(o.links);
  for (std::string id; std::getline(ids, id, ',');) {
    m.links().push_back(static_cast<std::uint32_t>(std::stoul(id)));
  }
  m.apply_at_step(o.apply_at);
  out.Write(m);
  while (cli::NowMonotonicNs() < deadline) {
    in.Wait(std::chrono::milliseconds(50));
    for (const auto& r : in.Take()) {
      if (r.data.revision() != o.revision) continue;
      std::printf("answer revision %u from %s applied %d step %lld: %s\n", r.data.revision(),
                  std::string(r.writer).c_str(), r.data.applied() ? 1 : 0,
                  static_cast<long long>(r.data.step()), r.data.reason().c_str());
      std::fflush(stdout);
      return 0;
    }
  }
  std::printf("no answer\n");
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  PokeOptions o;
  CLI::App app("publish one raw NetemChange (a test tool)");
  skein::cli::AddDdsOptions(app, &o.dds);
  app.add_option("--as", o.as, "participant name");
  app.add_option("--revision", o.revision);
  app.add_option("--p", o.p);
  app.add_option("--t-m", o.t_m);
  app.add_option("--tau-max", o.tau_max);
  app.add_option("--links", o.links, "flattened ids, comma separated");
  app.add_option("--apply-at", o.apply_at);
  app.add_option("--timeout", o.timeout_s);
  CLI11_PARSE(app, argc, argv);
  try {
    return Poke(o);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "skein-change-poke: %s\n", e.what());
    return 1;
  }
}

// The one set of rules for a netem change, from a change file (`skein-netem set`, the YAML loader)
// and from the wire (skein/netem_change, via dds::FromMsg): the same values are refused the same
// way, with the same reason.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "skein/config/load.h"
#include "skein/config/netem_change.h"
#include "skein/dds/convert.h"

namespace skein::config {
namespace {

std::string ParseError(const std::string& yaml) {
  try {
    ParseNetemChange(yaml, "change.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// The wire path: a change file's values sent as a request, converted back and validated.
std::optional<NetemChangeProblem> FromTheWire(const NetemChange& c, int num_agents) {
  dds::NetemChangeReport r{7, c};
  return ValidateNetemChange(dds::FromMsg(dds::ToMsg(r)).change, num_agents);
}

TEST(NetemChangeTest, OutOfRangeValuesAreRefusedNotCapped) {
  // tau_max 1000 was accepted and silently capped to 32 by netem.
  EXPECT_NE(ParseError("tau_max: 1000\n").find("outside [0, 32]"), std::string::npos)
      << ParseError("tau_max: 1000\n");
  EXPECT_EQ(ParseError("tau_max: 32\n"), "");
  EXPECT_NE(ParseError("tau_max: -1\n"), "");
  EXPECT_NE(ParseError("p: 2\n").find("not a probability"), std::string::npos);
  EXPECT_NE(ParseError("t_m: -0.5\n"), "");
  EXPECT_NE(ParseError("t_m: 1e9\n"), "");
  EXPECT_NE(ParseError("apply_at_step: -3\np: 0.5\n"), "");
  EXPECT_NE(ParseError("links: []\n").find("empty link list"), std::string::npos);
  EXPECT_NE(ParseError("links: [[1, 2], [2, 1]]\n").find("given twice"), std::string::npos);
  EXPECT_NE(ParseError("links: [[3, 3]]\n").find("itself"), std::string::npos);
  EXPECT_NE(ParseError("links: [[0, 3]]\n").find("< 1"), std::string::npos);
  EXPECT_NE(ParseError("{}\n").find("no change given"), std::string::npos);
}

TEST(NetemChangeTest, TheWireIsJudgedByTheSameRules) {
  NetemChange p2;
  p2.p = 2.0;  // refused by `skein-netem set`; the wire used to apply it
  ASSERT_TRUE(FromTheWire(p2, 4));
  EXPECT_EQ(FromTheWire(p2, 4)->reason, ValidateNetemChange(p2, 0)->reason);
  NetemChange tau;
  tau.tau_max_steps = 1000;
  ASSERT_TRUE(FromTheWire(tau, 4));
  EXPECT_EQ(FromTheWire(tau, 4)->key, "tau_max");
  NetemChange links;
  links.links = std::vector<core::Edge>{{0, 998}};  // [[1, 999]] in a swarm of 4
  ASSERT_TRUE(FromTheWire(links, 4));
  EXPECT_EQ(FromTheWire(links, 4)->Describe(), "links[0]: agent 999 is not in the swarm of 4");
  EXPECT_FALSE(ValidateNetemChange(links, 0));  // the swarm size is netem's to check
  // Only the exact sentinel -1 means "unchanged": a negative p or NaN is refused, not ignored.
  dds::NetemChangeReport odd{8, {}};
  odd.change.t_m_s = 0.5;
  msg::NetemChange m = dds::ToMsg(odd);
  m.p(-0.5);
  EXPECT_EQ(ValidateNetemChange(dds::FromMsg(m).change, 4)->key, "p");
  m.p(std::nan(""));
  EXPECT_EQ(ValidateNetemChange(dds::FromMsg(m).change, 4)->key, "p");
  m.p(-1.0);
  EXPECT_FALSE(ValidateNetemChange(dds::FromMsg(m).change, 4));
}

TEST(NetemChangeTest, AValidChangeLoads) {
  const NetemChange c = ParseNetemChange(
      "p: 0.5\nt_m: 0.6\ntau_max: 3\nlinks: [[1, 2], [2, 3]]\n"
      "apply_at_step: 100\n",
      "change.yaml");
  EXPECT_EQ(c.p, 0.5);
  EXPECT_EQ(c.t_m_s, 0.6);
  EXPECT_EQ(c.tau_max_steps, 3);
  ASSERT_TRUE(c.links);
  EXPECT_EQ((*c.links)[1].j, 2);
  EXPECT_EQ(c.apply_at_step, 100);
  EXPECT_FALSE(ValidateNetemChange(c, 3));
  EXPECT_TRUE(ValidateNetemChange(c, 2));  // agent 3 is not in a swarm of 2
}

}  // namespace
}  // namespace skein::config

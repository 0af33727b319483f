#include "hilsim/models/parameters.hpp"

#include <gtest/gtest.h>

#include <functional>

#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::models {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const ParameterError& e) {
    return e.what();
  }
  return "";
}

constexpr ParameterSpec kTau{"tau_s", "s", 1e-6, 10.0, "test"};

TEST(ParameterSet, OutOfRangeNamesLocationKeyAndRange) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", -1.0, "p.yaml:7:10", "s");
  std::string msg = message_of([&] { p.get(kTau, "lag1."); });
  EXPECT_NE(msg.find("p.yaml:7:10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lag1.tau_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[1e-06, 10]"), std::string::npos) << msg;
}

TEST(ParameterSet, MissingAndUnusedAreErrors) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", 0.5, "p.yaml:2:3", "s");
  p.set("lag1.tua_s", 0.5, "p.yaml:3:3", "s");
  EXPECT_NE(message_of([&] { p.get(kTau, "lag2."); }).find("p.yaml: missing parameter 'lag2.tau_s' (s)"),
            std::string::npos);
  p.get(kTau, "lag1.");
  std::string msg = message_of([&] { p.check_all_used(); });
  EXPECT_NE(msg.find("p.yaml:3:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lag1.tua_s"), std::string::npos) << msg;
}

TEST(ParameterSet, AMissingParameterNamesTheMisspeltOneBesideIt) {
  ParameterSet p("engine.yaml");
  p.set("geometry.bore_mm", 0.0827, "engine.yaml:16:31", "m");
  p.set("geometry.stroke_m", 0.093, "engine.yaml:17:31", "m");
  const std::string msg = message_of([&] { p.get({"geometry.bore_m", "m", 0.01, 0.5, "test"}); });
  EXPECT_NE(msg.find("missing parameter 'geometry.bore_m'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("engine.yaml:16:31 has 'geometry.bore_mm'"), std::string::npos) << msg;
  EXPECT_EQ(edit_distance("bore_m", "bore_mm"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  // Within two edits only: further off, no guess.
  EXPECT_EQ(did_you_mean("tau", {"tua", "y0"}), " (did you mean 'tua'?)");
  EXPECT_EQ(did_you_mean("speed", {"torque"}), "");
}

// hilsim converts no units: a value in other units than declared is refused, not read as if in them.
TEST(ParameterSet, AUnitOtherThanTheDeclaredOneIsRefused) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", 500.0, "p.yaml:2:10", "ms");
  const std::string msg = message_of([&] { p.get(kTau, "lag1."); });
  EXPECT_EQ(msg, "p.yaml:2:10: parameter 'lag1.tau_s' is in 'ms', expected 's' (hilsim converts no units)");
}

TEST(ParameterSet, ADeclaredDefaultServesAFileThatLeavesTheParameterOut) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", 0.5, "p.yaml:2:10", "s");
  LagParameters lag;
  lag.read_declared(p, "lag1.");
  EXPECT_EQ(lag.tau_s, 0.5);
  EXPECT_EQ(lag.y0, 0.0);  // declared default
  ASSERT_TRUE(p.entries().contains("lag1.y0"));  // now in the set, as an exported FMU lists it
  EXPECT_EQ(p.entries().at("lag1.y0").where, "p.yaml (the declared default)");
  p.set("lag1.y0", 2.5, "p.yaml:3:10", "1");
  lag.read_declared(p, "lag1.");
  EXPECT_EQ(lag.y0, 2.5);  // the file's value wins
}

// The field's type says what a value must be: a count whole, a switch 0 or 1.
struct Counted {
  int count;
  bool on;
#define COUNTED(X) X(count, "count", "1", 1, 4, "test") X(on, "on", "1", 0, 1, "test")
  HILSIM_PARAMETERS(COUNTED);
#undef COUNTED
};

TEST(ParameterSet, ACountMustBeWholeAndASwitchZeroOrOne) {
  static_assert(Counted::kParameters[0].kind == ParameterKind::whole);
  static_assert(Counted::kParameters[1].kind == ParameterKind::flag);
  ParameterSet p("p.yaml");
  p.set("count", 2.5, "p.yaml:1:8", "1");
  p.set("on", 1.0, "p.yaml:2:8", "1");
  Counted c{};
  EXPECT_EQ(message_of([&] { c.read_declared(p); }),
            "p.yaml:1:8: parameter 'count' is 2.5, expected a whole number in [1, 4]");
  p.set("count", 3.0, "p.yaml:1:8", "1");
  p.set("on", 0.5, "p.yaml:2:8", "1");
  EXPECT_EQ(message_of([&] { c.read_declared(p); }), "p.yaml:2:8: parameter 'on' is 0.5, expected 0 or 1");
  p.set("on", 1.0, "p.yaml:2:8", "1");
  c.read_declared(p);
  EXPECT_EQ(c.count, 3);
  EXPECT_TRUE(c.on);
}

}  // namespace
}  // namespace hilsim::models

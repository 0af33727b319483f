#include "hilsim/models/parameters.hpp"

#include <gtest/gtest.h>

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

TEST(ParameterSet, OutOfRangeNamesLocationKeyAndRange) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", -1.0, "p.yaml:7:10");
  std::string msg = message_of([&] { p.get("lag1.tau_s", 1e-6, 10.0); });
  EXPECT_NE(msg.find("p.yaml:7:10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lag1.tau_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[1e-06, 10]"), std::string::npos) << msg;
}

TEST(ParameterSet, MissingAndUnusedAreErrors) {
  ParameterSet p("p.yaml");
  p.set("lag1.tau_s", 0.5, "p.yaml:2:3");
  p.set("lag1.tua_s", 0.5, "p.yaml:3:3");
  EXPECT_NE(message_of([&] { p.get("lag1.y0", 0, 1); }).find("missing parameter 'lag1.y0'"), std::string::npos);
  p.get("lag1.tau_s", 0, 1);
  std::string msg = message_of([&] { p.check_all_used(); });
  EXPECT_NE(msg.find("p.yaml:3:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lag1.tua_s"), std::string::npos) << msg;
}

TEST(ParameterSet, AMissingParameterNamesTheMisspeltOneBesideIt) {
  ParameterSet p("engine.yaml");
  p.set("geometry.bore_mm", 0.0827, "engine.yaml:16:31");
  p.set("geometry.stroke_m", 0.093, "engine.yaml:17:31");
  const std::string msg = message_of([&] { p.get("geometry.bore_m", 0.01, 0.5); });
  EXPECT_NE(msg.find("missing parameter 'geometry.bore_m'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("engine.yaml:16:31 has 'geometry.bore_mm'"), std::string::npos) << msg;
  EXPECT_EQ(edit_distance("bore_m", "bore_mm"), 1u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
  // Within two edits only: further off, no guess.
  EXPECT_EQ(did_you_mean("tau", {"tua", "y0"}), " (did you mean 'tua'?)");
  EXPECT_EQ(did_you_mean("speed", {"torque"}), "");
}

}  // namespace
}  // namespace hilsim::models

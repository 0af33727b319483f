// The LCM logger as a run plugin: its `logging:` section read against its
// declarations, its build (an unwritable log is the environment's fault,
// named), and the plugin's place in a run: every worker's probe and the
// run's event sink.
#include "hilsim/logger/logger_plugin.hpp"

#include <gtest/gtest.h>

#include <sstream>

#include "hilsim/config/run_config.hpp"
#include "config_dir.hpp"

namespace hilsim::logger {
namespace {

std::string error_of(const std::string& path, LoggerSetup& log) { return testing::load_error(path, {}, {&log}); }

TEST(LoggerSetup, ReadsItsSection) {
  testing::ConfigDir files;
  LoggerSetup d;
  const config::RunConfig run = config::load_run_config(files.config(), {}, {&d});
  EXPECT_TRUE(d.enabled());  // on by default: every run leaves its LCM log
  if (!std::getenv("LCM_DEFAULT_URL")) {
    EXPECT_EQ(d.settings().url, resolve_url("", run.output_dir));  // run.lcmlog in the run folder
  }
  EXPECT_EQ(d.settings().every_n_steps, 1);
  EXPECT_EQ(d.settings().ring_capacity, 8192u);
  LoggerSetup c;
  config::load_run_config(files.config("", "logging:\n  url: udpm://239.1.1.1:7667?ttl=0\n  every_n_steps: 4\n"
                                           "  every:\n    HILSIM_SIGNALS_lag1: 10\n    HILSIM_TIMING_W0: 1\n"),
                          {}, {&c});
  EXPECT_EQ(c.settings().url, "udpm://239.1.1.1:7667?ttl=0");
  EXPECT_EQ(c.settings().every_n_steps, 4);
  ASSERT_EQ(c.settings().every.size(), 2u);
  EXPECT_EQ(c.settings().every[0].channel, "HILSIM_SIGNALS_lag1");
  EXPECT_EQ(c.settings().every[0].every_n_steps, 10);
  EXPECT_NE(c.settings().every[0].where.find("run.yaml:17:"), std::string::npos) << c.settings().every[0].where;
  LoggerSetup e;
  std::string msg = error_of(files.config("", "logging:\n  every:\n    HILSIM_SIGNALS_lag1: 0\n"), e);
  EXPECT_NE(msg.find("'logging.every.HILSIM_SIGNALS_lag1'"), std::string::npos) << msg;
  msg = error_of(files.config("", "logging:\n  ring_capacity: 0\n"), e);
  EXPECT_NE(msg.find("'logging.ring_capacity'"), std::string::npos) << msg;
  msg = error_of(files.config("", "logging:\n  drain_period: 0.1\n"), e);
  EXPECT_NE(msg.find("drain_period_s"), std::string::npos) << msg;  // did you mean
}

TEST(LoggerSetup, BuildsTheProbeAndSinkOfTheRun) {
  testing::ConfigDir files;
  LoggerSetup log;
  const config::RunConfig run = config::load_run_config(
      files.config("", "logging:\n  url: file://" + (files.path() / "run.lcmlog").string() + "?mode=w\n"), {}, {&log});
  executive::CoupledSystem system(run.assembly, run.partitions, run.coupling, run.communication_step_s, run.inputs);
  auto plugin = log.build({run, system, {}});
  ASSERT_NE(plugin, nullptr);
  EXPECT_STREQ(plugin->name(), "logging");
  EXPECT_NE(plugin->probe(), nullptr);
  EXPECT_NE(plugin->event_sink(), nullptr);
  std::ostringstream header;
  plugin->describe(header);
  EXPECT_NE(header.str().find("LCM log on file://"), std::string::npos) << header.str();
  // Off: no plugin.
  LoggerSetup off;
  config::load_run_config(files.config("", "logging:\n  enabled: false\n"), {}, {&off});
  EXPECT_EQ(off.build({run, system, {}}), nullptr);
}

TEST(LoggerSetup, AnUnwritableLogIsTheEnvironmentsFault) {
  testing::ConfigDir files;
  LoggerSetup log;
  const config::RunConfig run = config::load_run_config(
      files.config("", "logging:\n  url: file:///proc/hilsim_no/run.lcmlog?mode=w\n"), {}, {&log});
  executive::CoupledSystem system(run.assembly, run.partitions, run.coupling, run.communication_step_s, run.inputs);
  try {
    log.build({run, system, {}});
    FAIL() << "opened a log that cannot be written";
  } catch (const executive::EnvironmentError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("logging is enabled (logging.enabled in " + run.file + ") but ", 0), 0u)
        << e.what();
  }
}

}  // namespace
}  // namespace hilsim::logger

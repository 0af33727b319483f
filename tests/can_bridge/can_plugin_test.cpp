// The CAN bridge as a run plugin: its `can:` section read against its
// declarations, its build (the bindings, then the interface: a host without
// SocketCAN is the environment's fault, named), and its report section and
// header over the in-memory bus.
#include "hilsim/can_bridge/can_plugin.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "hilsim/can_bridge/dbc.hpp"
#include "hilsim/can_bridge/memory_bus.hpp"
#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/rt_thread.hpp"
#include "config_dir.hpp"
#include "engine_can_config.hpp"
#include "source_tree.hpp"
#include "vcan.hpp"

namespace hilsim::can_bridge {
namespace {

std::string error_of(const std::string& path, CanSetup& can, const config::Overrides& ov = {}) {
  return testing::load_error(path, ov, {&can});
}

TEST(CanSetup, ReadsItsSection) {
  testing::ConfigDir files;
  CanSetup can;
  std::string msg = error_of(files.config("", "can:\n  enabled: true\n"), can);
  EXPECT_NE(msg.find("'can.bindings': missing"), std::string::npos) << msg;
  // A bindings file that is not there: the key and its line, before anything is built.
  msg = error_of(files.config("", "can:\n  enabled: true\n  bindings: true\n"), can);
  EXPECT_EQ(msg, files.path().string() + "/run.yaml:15:3: 'can.bindings': '" + (files.path() / "true").string() +
                     "' does not exist (a path in a configuration file is relative to the file's folder)");
  files.write("b.yaml", "");
  files.write("can/b.yaml", "");
  msg = error_of(files.config("", "can:\n  enabled: true\n  bindings: b.yaml\n  priority: 100\n"), can);
  EXPECT_NE(msg.find("'can.priority'"), std::string::npos) << msg;
  config::load_run_config(files.config("  priority: 70\n", "can:\n  enabled: true\n  bindings: can/b.yaml\n"), {},
                          {&can});
  EXPECT_TRUE(can.settings().enabled);
  EXPECT_EQ(can.settings().interface_name, "vcan0");
  EXPECT_EQ(can.settings().bindings_file, (files.path() / "can/b.yaml").string());  // next to the config
  EXPECT_EQ(can.settings().bridge.io_thread.priority, 69);  // just below the workers
  EXPECT_EQ(can.settings().bridge.queue_ticks, 256u);
  config::Overrides ov;
  ov.settings = {{"can.interface=can1", "--can-interface can1"}};
  config::load_run_config(files.config(), ov, {&can});
  EXPECT_EQ(can.settings().interface_name, "can1");
  EXPECT_FALSE(can.settings().enabled);
  // ... where it does nothing, and says so.
  ASSERT_EQ(can.warnings().size(), 1u);
  EXPECT_EQ(can.warnings()[0], "--can-interface can1: 'can.interface' does nothing: the CAN bridge is off (can.enabled: false)");
  // A name is a name, whatever YAML would make of it.
  ov.settings = {{"can.interface=null", "--can-interface null", true}};
  config::load_run_config(files.config(), ov, {&can});
  EXPECT_EQ(can.settings().interface_name, "null");
  ov.settings = {{"can.queue_ticks=1", "--set can.queue_ticks=1"}};
  msg = error_of(files.config(), can, ov);
  EXPECT_EQ(msg.rfind("--set can.queue_ticks=1: 'can.queue_ticks': is 1, expected an integer in [2, 1048576]", 0), 0u)
      << msg;
}

TEST(CanSetup, InLockStepTheIoThreadTakesWorkerZerosCpuUnlessItHasOneOfItsOwn) {
  const std::vector<int> usable = executive::usable_cpus();
  if (usable.size() < 2) GTEST_SKIP() << "needs two usable CPUs";
  const int worker_cpu = usable.back(), own_cpu = usable.front();
  testing::ConfigDir files;
  CanSetup can;
  const auto workers = [](const std::string& cpu) {
    return "  workers:\n    - {cpu: " + cpu + ", partitions: [lag1, lag2]}\n";
  };
  const std::string section = "can:\n  enabled: true\n  bindings: b.yaml\n";
  files.write("b.yaml", "");
  config::Overrides lockstep;
  lockstep.settings = {{"run.mode=lockstep", "--mode lockstep"}};
  const std::string pinned = workers(std::to_string(worker_cpu));
  config::load_run_config(files.config(pinned, section), lockstep, {&can});
  EXPECT_EQ(can.settings().bridge.io_thread.core, worker_cpu);
  config::load_run_config(files.config(pinned, section + "  cpu: " + std::to_string(own_cpu) + "\n"), lockstep,
                          {&can});
  EXPECT_EQ(can.settings().bridge.io_thread.core, own_cpu);
  // Worker 0 unpinned: the bridge pins its thread where it starts (CanBridge::start).
  config::load_run_config(files.config(workers("-1"), section), lockstep, {&can});
  EXPECT_EQ(can.settings().bridge.io_thread.core, -1);
  config::load_run_config(files.config(pinned, section), {}, {&can});  // real time: left alone
  EXPECT_EQ(can.settings().bridge.io_thread.core, -1);
}

// A fault is judged on what it did: one after the run's end is refused, one past it said to end with it.
TEST(CanSetup, AFaultOutsideTheRunIsRefusedOrSaidToEndWithIt) {
  testing::ConfigDir files;
  CanSetup can;
  files.write("b.yaml", "");
  const std::string section = "can:\n  enabled: true\n  bindings: b.yaml\n  faults:\n";
  const std::string msg = error_of(files.config("", section + "    - {at_s: 1.0, input: lag1.u, kind: stuck, value: 2}\n"), can);
  EXPECT_EQ(msg.rfind(files.path().string() + "/run.yaml:17:7: fault 'lag1.u stuck at 2 from 1 s'", 0), 0u) << msg;
  EXPECT_NE(msg.find("' starts at or after the run's end (1 s): it would never act"), std::string::npos) << msg;
  config::load_run_config(files.config("", section + "    - {at_s: 0.5, until_s: 2, input: lag1.u, kind: stuck, value: 2}\n"),
                          {}, {&can});
  ASSERT_EQ(can.warnings().size(), 1u);
  EXPECT_NE(can.warnings()[0].find("' ends with the run at 1 s, not at its until_s"), std::string::npos) << can.warnings()[0];
}

TEST(CanSetup, RefusesACpuThisProcessCannotUse) {
  testing::ConfigDir files;
  CanSetup can;
  files.write("b.yaml", "");
  const std::string msg = error_of(files.config("", "can:\n  enabled: true\n  bindings: b.yaml\n  cpu: 4095\n"), can);
  EXPECT_NE(msg.find("'can.cpu': CPU 4095 does not exist here or is outside this process's affinity (it may use CPUs "),
            std::string::npos) << msg;
}

// engine_can.yaml without the other plugins' sections, its paths absolute
// (loaded with testing::engine_on_one_worker(): the one-CPU guest has no CPU 1).
std::string engine_can_config(const testing::ConfigDir& files, const std::string& interface_name) {
  std::ifstream in(testing::source_path("configs/engine_can.yaml"));
  std::string text, line;
  bool skipping = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] != ' ' && line[0] != '#') skipping = line == "logging:" || line == "trace:";
    if (skipping) continue;
    for (const char* rel : {"params/engine.yaml", "can/engine_bindings.yaml"})
      if (auto at = line.find(rel); at != std::string::npos)
        line.replace(at, std::string(rel).size(), testing::source_path(std::string("configs/") + rel));
    if (line.rfind("  interface:", 0) == 0) line = "  interface: " + interface_name;
    text += line + "\n";
  }
  return files.write("engine_can.yaml", text);
}

TEST(CanSetup, WithoutTheInterfaceTheRunIsRefusedByTheEnvironment) {
  testing::ConfigDir files;
  CanSetup can;
  const config::RunConfig cfg =
      config::load_run_config(engine_can_config(files, "hilsim_none0"), testing::engine_on_one_worker(), {&can});
  executive::CoupledSystem system(cfg.assembly, cfg.partitions, cfg.coupling, cfg.communication_step_s, cfg.inputs);
  try {
    can.build({cfg, system, {}});
    FAIL() << "built a bridge on an interface that does not exist";
  } catch (const executive::EnvironmentError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("CAN is enabled (can.enabled in " + cfg.file + ") but ", 0), 0u) << msg;
    EXPECT_NE(msg.find(testing::kernel_has_socketcan() ? "hilsim_none0" : "SocketCAN"), std::string::npos) << msg;
  }
}

TEST(CanPlugin, DescribesAndReportsTheBridge) {
  testing::ConfigDir files;
  CanSetup can;
  const config::RunConfig cfg = config::load_run_config(engine_can_config(files, "vcan0"), testing::engine_on_one_worker(), {&can});
  executive::CoupledSystem system(cfg.assembly, cfg.partitions, cfg.coupling, cfg.communication_step_s, cfg.inputs);
  Bindings bindings = load_bindings(can.settings().bindings_file, compiled_dbc(), system);
  MemoryBus bus;
  const std::size_t tx = bindings.transmit.size(), rx = bindings.receive.size();
  CanPlugin plugin(std::make_unique<CanBridge>(bus.open(bindings.receive_ids()), std::move(bindings), system,
                                               can.settings().bridge),
                   executive::Mode::afap);
  EXPECT_STREQ(plugin.name(), "can");
  EXPECT_EQ(plugin.observer(), static_cast<const executive::Observer*>(&plugin.bridge()));
  ASSERT_NE(plugin.event_catalog(), nullptr);
  EXPECT_EQ(plugin.event_catalog()->producer, "can_bridge");
  std::ostringstream header;
  plugin.describe(header);
  EXPECT_NE(header.str().find(std::to_string(tx) + " frames out, " + std::to_string(rx) + " command frames in"),
            std::string::npos)
      << header.str();
  EXPECT_NE(header.str().find("as fast as possible"), std::string::npos) << header.str();
  const nlohmann::json j = plugin.report();
  EXPECT_EQ(j["transmit"].size(), tx);
  EXPECT_EQ(j["receive"].size(), rx);
  EXPECT_EQ(j["bindings"], can.settings().bindings_file);
}

}  // namespace
}  // namespace hilsim::can_bridge

#include "hilsim/config/run_config.hpp"
#include "hilsim/executive/rt_thread.hpp"

#include <gtest/gtest.h>

#include <sched.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <vector>

#include "config_dir.hpp"
#include "source_tree.hpp"

namespace hilsim::config {
namespace {

namespace fs = std::filesystem;

Assignment set(const std::string& key_value) { return {key_value, "--set " + key_value}; }

// A plugin's setup as the configuration sees it, for the plugin-section
// mechanism (the real plugins' own tests read their sections).
struct ProbeSetup : PluginSetup {
  const KeyTable& keys() const override {
    static const KeyTable table{"probe", {
        integer("level", 3, 0, 10, "how much"),
        integer("priority", 0, 0, 99, "its thread's").defaults_to("`executive.priority` - 1"),
        path("where", "here", "a file"),
        other("every.<name>", "integer", "1", "per name"),
    }};
    return table;
  }
  void read(Section& s, const RunConfig& run) override {
    level = s.integer("level");
    priority = s.integer("priority", run.priority - 1);
    where = s.path("where");
    Section e = s.section("every");
    for (const auto& kv : e.node()) {
      const std::string name = kv.first.as<std::string>();
      every[name] = e.integer(name.c_str(), std::nullopt, 1, 100);
    }
    e.finish();
  }
  std::unique_ptr<executive::RunPlugin> build(const BuildContext&) const override { return nullptr; }
  long level = 0, priority = 0;
  std::string where;
  std::map<std::string, long> every;
};

class RunConfigTest : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& text) { return files_.write(name, text); }
  std::string config(const std::string& executive_extra = "", const std::string& tail = "") {
    return files_.config(executive_extra, tail);
  }
  std::string error_of(const std::string& path, const Overrides& ov = {}, const std::vector<PluginSetup*>& plugins = {}) {
    return testing::load_error(path, ov, plugins);
  }
  testing::ConfigDir files_;
  const fs::path& dir_ = files_.path();
};

TEST_F(RunConfigTest, ValidConfigLoadsAndAssembles) {
  RunConfig c = load_run_config(config());
  EXPECT_EQ(c.steps(), 1000);
  EXPECT_EQ(c.coupling, executive::Coupling::relaxed);
  ASSERT_EQ(c.partitions.size(), 2u);
  EXPECT_EQ(c.partitions[0].name, "lag1");
  EXPECT_EQ(c.partitions[1].solver.method, "rk4");
  ASSERT_EQ(c.inputs.size(), 1u);
  EXPECT_EQ(c.output_dir, "runs/run");
}

TEST_F(RunConfigTest, MisspeltKeyNamesFileLineAndKey) {
  std::string path = config("  couplnig: strict\n");
  std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":8:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'executive.couplnig': unknown key"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean 'coupling'"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, WrongTypeAndOutOfRangeSayWhatWasExpected) {
  std::string msg = error_of(config("  priority: high\n"));
  EXPECT_NE(msg.find("'executive.priority': expected an integer in [0, 99]"), std::string::npos) << msg;
  msg = error_of(config("  priority: 120\n"));
  EXPECT_NE(msg.find(":8:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("is 120, expected an integer in [0, 99]"), std::string::npos) << msg;
  msg = error_of(config("  coupling: loose\n"));
  EXPECT_NE(msg.find("expected one of: strict, relaxed"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, MissingParameterFileIsNamed) {
  std::string path = write("run.yaml", "model:\n  name: two_lags\n  parameters: params/nope.yaml\n");
  std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":3:3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("nope.yaml' does not exist"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, BadParameterValueNamesTheParameterFileLine) {
  write("params/lags.yaml",
        "lag1:\n  tau_s: {value: -3, unit: s, source: test}\n  y0: {value: 0.0, unit: '1', source: test}\n"
        "lag2:\n  tau_s: {value: 0.5, unit: s, source: test}\n  y0: {value: 0.0, unit: '1', source: test}\n");
  std::string msg = error_of(config());
  EXPECT_NE(msg.find("lags.yaml:2:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lag1.tau_s"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, ParameterWithoutUnitIsRejected) {
  write("params/lags.yaml", "lag1:\n  tau_s: {value: 0.5, source: test}\n");
  std::string msg = error_of(config());
  EXPECT_NE(msg.find("'lag1.tau_s.unit': missing"), std::string::npos) << msg;
}

// A misspelt partition is offered the partitions there are.
TEST_F(RunConfigTest, AnUnknownPartitionIsOfferedTheRealOnes) {
  const std::string msg = error_of(config("", "partitions:\n  lagg1: {method: euler}\n"));
  EXPECT_NE(msg.find("'partitions.lagg1': unknown key (did you mean 'lag1'?); expected one of: lag1, lag2"),
            std::string::npos)
      << msg;
}

TEST_F(RunConfigTest, UnknownPartitionsAndExternalInputsAreErrors) {
  std::string msg = error_of(config("  order: [lag1, lag3]\n"));
  EXPECT_NE(msg.find("no partition called 'lag3'"), std::string::npos) << msg;
  msg = error_of(config("  order: [lag1]\n"));
  EXPECT_NE(msg.find("partition 'lag2' must appear exactly once"), std::string::npos) << msg;
  msg = error_of(config("", "partitions:\n  lag9: {method: euler}\n"));
  EXPECT_NE(msg.find("'partitions.lag9': unknown key"), std::string::npos) << msg;
  msg = error_of(config("", "  lag2.u: 3.0\n"));
  EXPECT_NE(msg.find("'inputs.lag2.u': unknown key"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, SolverStepLongerThanCommunicationStepNamesThePartition) {
  std::string msg = error_of(config("", "partitions:\n  lag2: {step_s: 0.01}\n"));
  EXPECT_NE(msg.find("'partitions.lag2.step_s'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("longer than executive.communication_step_s"), std::string::npos) << msg;
}

TEST_F(RunConfigTest, BadSolverSettingsNameThePartitionAndKey) {
  const std::pair<const char*, const char*> cases[] = {
      {"lag2: {step_s: 0.0}", "'partitions.lag2.step_s'"},
      {"lag2: {method: cvode_bdf, rtol: 0.0}", "'partitions.lag2.rtol'"},
      {"lag2: {method: cvode_bdf, atol: -1e-6}", "'partitions.lag2.atol'"},
      {"lag2: {method: cvode_bdf, max_order: 6}", "'partitions.lag2.max_order'"},
      {"lag2: {method: cvode_adams, max_steps: 0}", "'partitions.lag2.max_steps'"},
      {"lag2: {method: linearly_implicit_euler, jacobian_refresh: 0}", "'partitions.lag2.jacobian_refresh'"},
      {"lag2: {method: rk5}", "'partitions.lag2.method'"},
  };
  for (const auto& [yaml, key] : cases) {
    const std::string msg = error_of(config("", std::string("partitions:\n  ") + yaml + "\n"));
    EXPECT_NE(msg.find(key), std::string::npos) << yaml << " -> " << msg;
    EXPECT_NE(msg.find("run.yaml:"), std::string::npos) << msg;
  }
  const std::string msg = error_of(config("", "partitions:\n  lag2: {method: rk5}\n"));
  EXPECT_NE(msg.find("cvode_bdf"), std::string::npos) << msg;  // the choices are listed
}

TEST_F(RunConfigTest, SolverSettingsReachTheirPartition) {
  RunConfig c = load_run_config(config(
      "", "partitions:\n  lag2: {method: cvode_bdf, step_s: 0.001, rtol: 1e-6, atol: 1e-8, max_order: 3, "
          "max_steps: 40}\n"));
  ASSERT_EQ(c.partitions.size(), 2u);
  const auto& s = c.partitions[1].solver;
  EXPECT_EQ(c.partitions[1].name, "lag2");
  EXPECT_EQ(s.method, "cvode_bdf");
  EXPECT_DOUBLE_EQ(s.rtol, 1e-6);
  EXPECT_DOUBLE_EQ(s.atol, 1e-8);
  EXPECT_EQ(s.max_order, 3);
  EXPECT_EQ(s.max_steps, 40);
  EXPECT_EQ(c.partitions[0].solver.method, "rk4");  // the default
}

TEST_F(RunConfigTest, WorkersMapEveryPartitionOnceToAnExistingCpu) {
  RunConfig c = load_run_config(config("  workers:\n    - {cpu: 0, partitions: [lag2]}\n    - {partitions: [lag1]}\n"));
  ASSERT_EQ(c.executive.workers.size(), 2u);
  EXPECT_EQ(c.executive.workers[0].rt.core, 0);
  EXPECT_EQ(c.executive.workers[0].partitions, std::vector<std::size_t>{1});
  EXPECT_EQ(c.executive.workers[1].rt.core, -1);
  EXPECT_EQ(c.executive.workers[1].rt.priority, 80);
}

TEST_F(RunConfigTest, WorkerMistakesAreNamed) {
  std::string msg = error_of(config("  workers:\n    - {cpu: 1000, partitions: [lag1, lag2]}\n"));
  EXPECT_NE(msg.find("'executive.workers[0].cpu': CPU 1000 does not exist here"), std::string::npos) << msg;
  msg = error_of(config("  workers:\n    - {cpu: 0, partitions: [lag1]}\n    - {cpu: 0, partitions: [lag2]}\n"));
  EXPECT_NE(msg.find("'executive.workers[1].cpu': CPU 0 already has a worker"), std::string::npos) << msg;
  msg = error_of(config("  workers:\n    - {partitions: [lag1, lag2]}\n    - {partitions: [lag2]}\n"));
  EXPECT_NE(msg.find("partition 'lag2' is already mapped to executive.workers[0]"), std::string::npos) << msg;
  msg = error_of(config("  workers:\n    - {partitions: [lag1]}\n"));
  EXPECT_NE(msg.find("partition 'lag2' is mapped to no worker"), std::string::npos) << msg;
  msg = error_of(config("  workers:\n    - {partitions: [lag1, lag7]}\n"));
  EXPECT_NE(msg.find("no partition called 'lag7'"), std::string::npos) << msg;
  msg = error_of(config("  workers:\n    - {partitions: [lag2, lag1]}\n"));
  EXPECT_NE(msg.find("in executive.order"), std::string::npos) << msg;
}

// A worker's CPU must be one this process may run on, not just one below the
// count: under `taskset -c 1` (a campaign's slot) CPU 1 is the one to accept.
TEST_F(RunConfigTest, WorkerCpusAreCheckedAgainstTheAffinityMask) {
  const std::vector<int> cpus = executive::usable_cpus();
  if (cpus.size() < 2) GTEST_SKIP() << "needs two CPUs to narrow the mask to one";
  const int first = cpus.front(), last = cpus.back();
  cpu_set_t all;
  ASSERT_EQ(sched_getaffinity(0, sizeof all, &all), 0);
  // The whole mask again however the test ends: the tests after it run in this thread.
  struct Restore {
    cpu_set_t set;
    ~Restore() { sched_setaffinity(0, sizeof set, &set); }
  } restore{all};
  cpu_set_t only_last;
  CPU_ZERO(&only_last);
  CPU_SET(last, &only_last);
  ASSERT_EQ(sched_setaffinity(0, sizeof only_last, &only_last), 0);
  ASSERT_EQ(executive::usable_cpus(), std::vector<int>{last});
  EXPECT_EQ(error_of(config("  workers:\n    - {cpu: " + std::to_string(last) + ", partitions: [lag1, lag2]}\n")),
            "");
  const std::string on_first =
      error_of(config("  workers:\n    - {cpu: " + std::to_string(first) + ", partitions: [lag1, lag2]}\n"));
  EXPECT_NE(on_first.find("CPU " + std::to_string(first) + " does not exist here or is outside this process's "
                          "affinity (it may use CPUs " + std::to_string(last) + ";"),
            std::string::npos)
      << on_first;
}

TEST_F(RunConfigTest, OverrunPolicyStopAfterNeedsN) {
  std::string msg = error_of(config("  overrun_policy: stop_after\n"));
  EXPECT_NE(msg.find("'executive.stop_after_n': missing; expected an integer in [1, 1000000000]"), std::string::npos) << msg;
  RunConfig c = load_run_config(config("  overrun_policy: stop_after\n  stop_after_n: 3\n"));
  EXPECT_EQ(c.executive.overrun_policy, executive::OverrunPolicy::stop_after);
  EXPECT_EQ(c.executive.stop_after_n, 3);
}

TEST_F(RunConfigTest, PacingAndCpuLatency) {
  RunConfig d = load_run_config(config());
  EXPECT_EQ(d.executive.pacing, executive::Pacing::sleep);
  EXPECT_EQ(d.executive.cpu_latency_us, 0);
  EXPECT_EQ(d.executive.spin_margin_ns, std::llround(kDefaultSpinMarginUs * 1e3));
  RunConfig c = load_run_config(config("  pacing: hybrid\n  spin_margin_us: 80\n  cpu_latency_us: -1\n"));
  EXPECT_EQ(c.executive.pacing, executive::Pacing::hybrid);
  EXPECT_EQ(c.executive.spin_margin_ns, 80'000);
  EXPECT_EQ(c.executive.cpu_latency_us, -1);
  EXPECT_EQ(load_run_config(config("  pacing: spin\n")).executive.pacing, executive::Pacing::spin);
  std::string msg = error_of(config("  pacing: busy\n"));
  EXPECT_NE(msg.find("'executive.pacing'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("hybrid"), std::string::npos) << msg;
  msg = error_of(config("  cpu_latency_us: -2\n"));
  EXPECT_NE(msg.find("'executive.cpu_latency_us'"), std::string::npos) << msg;
  msg = error_of(config("  spin_margin_us: -5\n"));
  EXPECT_NE(msg.find("'executive.spin_margin_us'"), std::string::npos) << msg;
}

// A value given on the command line is blamed on the option, not on the
// file's line; a duration that is nearly right shows the digits that differ.
TEST_F(RunConfigTest, ErrorsInCommandLineValuesNameTheOption) {
  Overrides ov;
  ov.settings = {set("solver.method=rk5")};
  std::string msg = error_of(config(), ov);
  EXPECT_EQ(msg.rfind("--set solver.method=rk5: 'solver.method': is 'rk5'", 0), 0u) << msg;
  ov.settings = {set("executive.workers=[{cpu: -1, partitions: [lag1, lag3]}]")};
  msg = error_of(config(), ov);
  EXPECT_EQ(msg.rfind("--set executive.workers=[{cpu: -1, partitions: [lag1, lag3]}]: ", 0), 0u) << msg;
  ov = {};
  ov.duration_s = 0.0100001;
  msg = error_of(config(), ov);
  EXPECT_EQ(msg, "--duration 0.0100001: 'run.duration_s' (0.0100001 s) is not a whole number of communication "
                 "steps (0.001 s)");
  // An unknown key given with --set is the option's too.
  ov = {};
  ov.settings = {set("executive.paceing=hybrid")};
  msg = error_of(config(), ov);
  EXPECT_EQ(msg.rfind("--set executive.paceing=hybrid: 'executive.paceing': unknown key (did you mean 'pacing'?)", 0),
            0u)
      << msg;
  // A mistake in the file is still the file's, with its line.
  EXPECT_NE(error_of(config("  coupling: loose\n")).find("run.yaml:8:"), std::string::npos)
      << error_of(config("  coupling: loose\n"));
}

// Paths written in a config are the config's; the default output folder is
// the working folder's, as is --out.
TEST_F(RunConfigTest, OutputDirInTheFileIsRelativeToIt) {
  const std::string path = config();
  EXPECT_EQ(load_run_config(path).output_dir, "runs/run");
  const std::string text = [&] {
    std::ifstream f(path);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  write("run.yaml", "run:\n  output_dir: out/here\n" + text.substr(text.find("model:")));
  EXPECT_EQ(load_run_config(path).output_dir, (dir_ / "out/here").lexically_normal().string());
  Overrides ov;
  ov.output_dir = "elsewhere";
  EXPECT_EQ(load_run_config(path, ov).output_dir, "elsewhere");
}

// On the command line (--set, --out) a path is the working folder's, as a
// user types it next to --save-state; written in the file, the file's. A
// folder is named as "a/b", never "a/b/" or "a/../b".
TEST_F(RunConfigTest, PathsGivenOnTheCommandLineAreTheWorkingFoldersAndPrintedNormal) {
  Overrides ov;
  ov.settings = {set("run.output_dir=out/here/"), set("run.initial_state=runs/state.json")};
  RunConfig c = load_run_config(config(), ov);
  EXPECT_EQ(c.output_dir, "out/here");
  EXPECT_EQ(c.initial_state, "runs/state.json");
  ov = {};
  ov.output_dir = "/tmp/x/../y/";
  EXPECT_EQ(load_run_config(config(), ov).output_dir, "/tmp/y");
  EXPECT_EQ(load_run_config((dir_ / "params/../run.yaml").string()).file, (dir_ / "run.yaml").string());
  // A file to read that is not there names its key and how its path was read.
  ov = {};
  ov.settings = {set("model.parameters=params/none.yaml")};
  EXPECT_EQ(error_of(config(), ov), "--set model.parameters=params/none.yaml: 'model.parameters': 'params/none.yaml' "
                                    "does not exist (a path on the command line is relative to the working folder)");
  write("run.yaml", "model:\n  name: two_lags\n  parameters: params\n");
  EXPECT_EQ(error_of(dir_ / "run.yaml"), (dir_ / "run.yaml").string() + ":3:3: 'model.parameters': '" +
                                             (dir_ / "params").string() + "' is a folder; expected a file (a path in a "
                                             "configuration file is relative to the file's folder)");
}

// --duration replaces the file's value, which is still checked as the file's:
// each mistake blamed on where it is.
TEST_F(RunConfigTest, DurationMistakesAreBlamedOnTheFileOrTheOptionThatHasThem) {
  const std::string text = [&] {
    std::ifstream f(config());
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  write("run.yaml", "run:\n  duration_s: -1\n" + text.substr(text.find("model:")));
  Overrides ov;
  ov.duration_s = 0.002;
  EXPECT_EQ(error_of(dir_ / "run.yaml", ov).rfind((dir_ / "run.yaml").string() + ":2:3: 'run.duration_s': is -1", 0), 0u)
      << error_of(dir_ / "run.yaml", ov);
  ov.duration_s = 1e8;
  EXPECT_EQ(error_of(config(), ov), "--duration 1e+08: 'run.duration_s': is 1e+08, expected a number in [1e-06, 1e+06]");
}

// A scenario, campaign or ECU calibration given to `hilsim run` is named for what it is.
TEST_F(RunConfigTest, AFileOfTheEcuSideIsNamedWithTheCommandThatRunsIt) {
  const std::string scenario = write("s.yaml", "name: x\nsimulator: run.yaml\nduration_s: 1\n");
  EXPECT_EQ(error_of(scenario), scenario + ": this is a closed-loop scenario (it has 'simulator:'), not a simulator "
                                "configuration; run it with `ecu-stub scenario " + scenario + "`. `hilsim run` takes a "
                                "file with a 'model:' section, such as configs/engine_2500rpm.yaml");
  const std::string campaign = write("c.yaml", "scenarios: [s.yaml]\ngrid: {}\n");
  EXPECT_NE(error_of(campaign).find("this is a campaign (it has 'scenarios:')"), std::string::npos);
  EXPECT_NE(error_of(testing::source_path("configs/ecu/ecu_stub.yaml")).find("this is an ECU calibration"),
            std::string::npos);
}

// A solver key that no partition's method reads does nothing: a warning
// naming where it was written, not silence; the shipped configs have none.
TEST_F(RunConfigTest, SolverKeysThatTheMethodDoesNotReadAreWarnedOf) {
  Overrides ov;
  ov.settings = {set("partitions.lag1.rtol=1e-3")};
  RunConfig c = load_run_config(config(), ov);
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_EQ(c.warnings[0], "--set partitions.lag1.rtol=1e-3: 'partitions.lag1.rtol' does nothing under rk4; it is "
                           "read by cvode_bdf, cvode_adams");
  c = load_run_config(config("", "partitions:\n  lag2:\n    method: cvode_bdf\n    rtol: 1e-6\n    jacobian_refresh: 3\n"));
  ASSERT_EQ(c.warnings.size(), 1u);  // rtol is read there; jacobian_refresh is linearly implicit Euler's
  EXPECT_EQ(c.warnings[0].rfind((dir_ / "run.yaml").string() + ":17:5: 'partitions.lag2.jacobian_refresh' does nothing "
                                "under cvode_bdf; it is read by linearly_implicit_euler", 0), 0u) << c.warnings[0];
  // A default in solver: counts as read when one partition's method reads it.
  c = load_run_config(config("", "partitions:\n  lag2:\n    method: cvode_adams\n"), {{}, {}, {}, {}, {set("solver.rtol=1e-6")}});
  EXPECT_TRUE(c.warnings.empty()) << c.warnings[0];
  for (const char* shipped : {"configs/two_lags.yaml", "configs/engine_2500rpm.yaml", "configs/engine_can.yaml",
                              "configs/engine_full_load_3000rpm.yaml"})
    EXPECT_TRUE(load_core_config(testing::source_path(shipped)).warnings.empty()) << shipped;
}

// --set reaches every kind of key the README lists, checked as if in the file.
TEST_F(RunConfigTest, SetReachesEveryKindOfKey) {
  Overrides ov;
  ov.settings = {set("executive.coupling=strict"),          // plain
                 set("partitions.lag2.method=euler"),       // per partition
                 set("inputs.lag1.u=2.5"),                  // an input: its name has a dot
                 set("probe.every.a=10"),                   // a plugin's map
                 set("executive.workers=[{cpu: -1, partitions: [lag1, lag2]}]")};  // a YAML value
  ProbeSetup probe;
  RunConfig c = load_run_config(config(), ov, {&probe});
  EXPECT_EQ(c.coupling, executive::Coupling::strict);
  EXPECT_EQ(c.partitions[1].solver.method, "euler");
  ASSERT_EQ(c.inputs.size(), 1u);
  EXPECT_EQ(c.inputs[0].name, "lag1.u");
  EXPECT_DOUBLE_EQ(c.inputs[0].value, 2.5);
  EXPECT_EQ(probe.every, (std::map<std::string, long>{{"a", 10}}));
  EXPECT_EQ(c.executive.workers.size(), 1u);
  // A name that is not an input is named whole.
  ov.settings = {set("inputs.lag3.u=1")};
  const std::string msg = error_of(config(), ov);
  EXPECT_NE(msg.find("'inputs.lag3.u': unknown key"), std::string::npos) << msg;
}

// A plugin's section is read by its setup against the plugin's KeyTable:
// defaults, ranges, a derived default, unknown keys and --set, like the core's.
TEST_F(RunConfigTest, PluginSectionsAreReadAgainstTheirDeclarations) {
  ProbeSetup probe;
  RunConfig d = load_run_config(config("  priority: 70\n"), {}, {&probe});
  EXPECT_EQ(probe.level, 3);
  EXPECT_EQ(probe.priority, 69);  // derived: below the workers
  EXPECT_EQ(probe.where, (dir_ / "here").string());  // next to the config
  std::string msg = error_of(config("", "probe:\n  level: 11\n"), {}, {&probe});
  EXPECT_NE(msg.find("'probe.level': is 11, expected an integer in [0, 10]"), std::string::npos) << msg;
  msg = error_of(config("", "probe:\n  levle: 1\n"), {}, {&probe});
  EXPECT_NE(msg.find("'probe.levle': unknown key (did you mean 'level'?)"), std::string::npos) << msg;
  Overrides ov;
  ov.settings = {{"probe.level=12", "--probe-level 12"}};
  msg = error_of(config(), ov, {&probe});
  EXPECT_EQ(msg.rfind("--probe-level 12: 'probe.level'", 0), 0u) << msg;
  // Without the plugin its section is an unknown key.
  msg = error_of(config("", "probe:\n  level: 1\n"));
  EXPECT_NE(msg.find("'probe': unknown key"), std::string::npos) << msg;
}

// Reading a key that its table does not declare is a bug, caught by the
// first test that reaches it.
TEST_F(RunConfigTest, ReadingAnUndeclaredKeyIsRefused) {
  struct Undeclared final : ProbeSetup {
    void read(Section& s, const RunConfig&) override { s.integer("depth"); }
  } undeclared;
  EXPECT_THROW(load_run_config(config(), {}, {&undeclared}), std::logic_error);
}

TEST_F(RunConfigTest, YamlSyntaxErrorHasALine) {
  std::string path = write("run.yaml", "run:\n  duration_s: [1,\n");
  std::string msg = error_of(path);
  EXPECT_NE(msg.find(path + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

}  // namespace
}  // namespace hilsim::config

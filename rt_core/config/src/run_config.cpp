#include "hilsim/config/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/solvers/integrator.hpp"
#include "system_model.hpp"

namespace hilsim::config {

namespace fs = std::filesystem;

std::vector<std::string> mode_names() {
  std::vector<std::string> names;
  for (executive::Mode m : executive::kModes) names.push_back(executive::to_string(m));
  return names;
}

// The core's keys. Docs are one line each in docs/configuration.md.
const KeyTable kRun{"run", {
    number("duration_s", 3.0, 1e-6, 1e6, "simulated time; a whole number of communication steps (`--duration`)"),
    choice("mode", "realtime", mode_names(),
           "paced to the wall clock; as fast as possible with the same results; or lock-step: as fast as "
           "possible, waiting at each CAN tick for the controller's answer (needs `can.enabled`) (`--mode`)"),
    number("realtime_factor", 1.0, 1e-3, 1e3,
           "simulated seconds per wall second; below 1 slows the run down (`--realtime-factor`)"),
    path("output_dir", "",
         "where report.json and outputs.csv go; written in the file it is relative to the file, like every path "
         "in it; the default, `--out` and `--set` are relative to the working folder").defaults_to("`runs/<config name>`"),
    path("initial_state", "",
         "a state file saved by `hilsim run --save-state FILE` (FILE relative to the working folder, as with "
         "`--set run.initial_state=FILE`): the run goes on from where that one stopped "
         "(the same model, layout and coupling; at another communication step a warm start; its clock restarts at 0)").defaults_to("the model's initial state"),
}};

std::vector<std::string> model_names() {
  std::vector<std::string> names = models::known_models();
  names.push_back("system");
  return names;
}

const KeyTable kModel{"model", {
    choice("name", std::nullopt, model_names(),
           "a model of the catalog, or `system`: one made here of components (FMUs, built-in parts)"),
    path("parameters", std::nullopt, "the parameter file (see below); none for `system`")
        .defaults_to("required (not for `system`)"),
    choice("layout", "partitioned", {"partitioned", "monolithic"},
           "the model's own partitioning (engine: `airpath`, `cyl1`..`cyl4`; otherwise one partition per "
           "component), or one partition holding all (the reference)"),
    other("components", "list", "required for `system`",
          "`- {name: N, fmu: FILE, parameters: {var: value}, states_as_outputs: false}` for an FMI 2.0 or 3.0 "
          "model-exchange FMU (start values of its parameters, inputs and states, of any type: a String as a "
          "string, a Binary in hex digits; its continuous states also as outputs), or `- {name: N, part: first_order_lag, parameters: {tau_s: T, y0: Y}}`; "
          "see \"Your own model as an FMU\""),
    other("connections", "list", "none",
          "`system`: `- [component.output, component.input]`, ports of one unit; inputs nobody feeds are the run's "
          "`inputs:`"),
    other("partitions", "map", "one partition per component",
          "`system`: `name: [components]`, each component in exactly one"),
}};

const KeyTable kExecutive{"executive", {
    number("communication_step_s", 1e-3, 1e-6, 1.0, "the period at which partitions exchange outputs"),
    choice("coupling", "relaxed", {"strict", "relaxed"},
           "strict: inputs from partitions earlier in the order are of the same step (Gauss-Seidel); relaxed: "
           "all inputs are one step old (Jacobi, the paper's U2(t) = Y1(t-h))"),
    choice("input_hold", "zero", {"zero", "first"},
           "how an input from another partition is held over a communication step: constant (zero-order hold), "
           "or along a line with the slope of its last two samples (first-order hold: a value extrapolated from "
           "the instant it was taken, which removes the relaxed delay to first order; a flow's mean rate on a line "
           "centred on its step, so that it stays conserved). The inputs are then nearly continuous and CVODE "
           "can stride across boundaries (`solver.input_restart_threshold`); measured in bench/results.md, "
           "experiments 3 and 5. External inputs, and outputs that change only at events (a cycle's result, an "
           "FMU's discrete variable), are always held"),
    other("order", "list", "assembly order", "the strict order; lists every partition once"),
    other("workers", "list", "one unpinned worker with all partitions",
          "the core map: `- {cpu: N, partitions: [a, b]}` per worker thread; every partition in exactly one "
          "worker, listed in `executive.order`; each CPU (which must exist) at most once; `cpu: -1` (default) "
          "leaves it unpinned"),
    integer("priority", 80, 0, 99,
            "SCHED_FIFO priority of every worker (0: SCHED_OTHER); refused permission falls back to SCHED_OTHER "
            "with a warning in the summary and report"),
    boolean("lock_memory", true, "`mlockall` before the run"),
    choice("clock", "auto", {"auto", "tsc", "monotonic"},
           "the workers' time base: the TSC (read without a system call; its rate calibrated against "
           "CLOCK_MONOTONIC over 20 ms at start, its drift from it at the end in the report), or CLOCK_MONOTONIC. "
           "auto takes the TSC where the CPU reports `constant_tsc` and `nonstop_tsc`; tsc where it does not is "
           "refused (exit 3). Sleeping to a release always goes through CLOCK_MONOTONIC"),
    choice("pacing", "sleep", {"sleep", "spin", "hybrid"},
           "how a worker waits for its release: `clock_nanosleep` to it (the CPU is free between steps); poll the "
           "clock (wakes within a microsecond, holds the CPU); or sleep until `spin_margin_us` before it, then "
           "poll. A worker that polls its whole period (spin, or hybrid with a margin at least the period) at "
           "SCHED_FIFO on every usable CPU, or under real-time throttling, is warned about at start and in the "
           "report"),
    number("spin_margin_us", kDefaultSpinMarginUs, 0.0, 1e6,
           "hybrid: how long before each release the polling starts; the default is above the wake latency that "
           "sleeping reaches with the CPU latency request held on the development VM (bench/results.md); a margin "
           "as long as the period polls throughout"),
    // The kernel's limit for a PM QoS CPU latency request is an s32 of us.
    integer("cpu_latency_us", 0, -1, 2'000'000'000,
            "PM QoS CPU latency request held on `/dev/cpu_dma_latency` for a real-time run (as cyclictest does): "
            "no CPU enters an idle state whose exit latency exceeds it; -1 leaves the idle states alone. Refused "
            "(no permission, no device): a warning with the reason in the summary and report. The descriptor is "
            "close-on-exec: no process hilsim starts inherits it"),
    choice("overrun_policy", "continue", {"continue", "skip", "stop_after"},
           "after a step ends past its deadline: run the next steps late until caught up; drop the releases "
           "already missed (counted); or end the run after `stop_after_n` consecutive overruns (warm-up is not "
           "judged: a worker's steps before its first one on time, within the first 100 ms; they are still "
           "counted)"),
    integer("stop_after_n", 0, 0, 1'000'000'000, "the consecutive-overrun limit, at least 1")
        .defaults_to("required with `stop_after`"),
}};

// solver: and each partitions.<name>: (over solver:).
const KeyTable kSolver{"solver", {
    choice("method", solvers::SolverSettings{}.method, solvers::known_methods(),
           "default integrator of every partition (see Solvers)"),
    number("step_s", solvers::SolverSettings{}.step_s, 1e-9, 10.0,
           "fixed integration step; for CVODE its longest internal step (set it to the communication step to let "
           "CVODE stride); no longer than the communication step"),
    number("rtol", solvers::SolverSettings{}.rtol, 1e-14, 1.0, "CVODE: relative tolerance"),
    number("atol", solvers::SolverSettings{}.atol, 1e-20, 1e6,
           "CVODE: absolute tolerance, as a fraction of each state's nominal magnitude"),
    integer("max_order", solvers::SolverSettings{}.max_order, 0, 12,
            "CVODE: highest order; 0 = the method's own (BDF 5, Adams 12); BDF at most 5"),
    integer("max_steps", solvers::SolverSettings{}.max_steps, 1, 1'000'000'000,
            "CVODE: internal steps allowed in one communication step; more ends the run (CV_TOO_MUCH_WORK)"),
    integer("jacobian_refresh", solvers::SolverSettings{}.jacobian_refresh, 1, 1'000'000'000,
            "linearly implicit Euler: steps between finite-difference Jacobians (also refreshed after each event)"),
    choice("jacobian", "grouped", {"grouped", "dense"},
           "CVODE BDF and linearly implicit Euler: finite differences of df/dx, one right-hand side per group of "
           "columns that share no row (the pattern learned from the first dense ones, then checked), or one per state"),
    integer("jacobian_learn", solvers::JacobianSettings{}.learn, 1, 1'000'000'000,
            "grouped: dense Jacobians that learn the pattern before grouping (enough to see every phase of a cycle)"),
    integer("jacobian_check_every", solvers::JacobianSettings{}.check_every, 0, 1'000'000'000,
            "grouped: every N-th Jacobian after them dense again, widening the pattern with what it finds; 0 = never"),
    choice("linear_solver", solvers::SolverSettings{}.linear_solver, {"klu", "dense"},
           "CVODE BDF: the Newton iteration's linear solver, sparse LU (KLU) on the Jacobian's pattern or SUNDIALS' "
           "dense LU"),
    choice("restart_events", "jumps", {"jumps", "all"},
           "CVODE: restart only at the crossings where the model says the right-hand side jumps (the others are "
           "located and updated with its history kept), or at every crossing"),
    number("input_restart_threshold", solvers::SolverSettings{}.input_restart_threshold, 0.0, 1.0,
           "CVODE: at a communication boundary, restart only if an input jumped (a held value changed; under "
           "`executive.input_hold: first`, the new line starts off the last one's end) by more than this share of "
           "the largest magnitude it has had at a boundary in this run; 0 = at any change"),
    integer("jacobian_max_age", solvers::SolverSettings{}.jacobian_max_age, 0, 1'000'000'000,
            "CVODE BDF: a restart (event, new inputs) reuses the last Jacobian if it was differenced at most this "
            "many steps before; 0 = never (CVODE takes a fresh one every 51 steps and after a Newton failure)"),
}};

const KeyTable kPartitions{"partitions", {
    other("<name>.<key>", "as `solver.<key>`", "`solver:`'s",
          "per-partition overrides of any solver key; `<name>` must be a partition; errors name it "
          "(`partitions.cyl1.rtol`)"),
}};

const KeyTable kInputs{"inputs", {
    other("<component>.<input>", "number", "required for each, but fault inputs and FMU inputs",
          "constant value of every external input (e.g. `lag1.u`); the plant's fault inputs "
          "(`cyl2.misfire`, `airpath.boost_leak_area`) default to healthy, an FMU's inputs to their start values"),
}};

std::int64_t RunConfig::steps() const { return executive.steps; }

const Key& core_key(const std::string& section, const std::string& name) {
  for (const KeyTable* t : core_keys())
    if (t->section == section) return t->at(name);
  throw std::logic_error("no configuration section '" + section + "'");
}

std::vector<const KeyTable*> core_keys() { return {&kRun, &kModel, &kExecutive, &kSolver, &kPartitions, &kInputs}; }

namespace {

void flatten(const YAML::Node& node, const std::string& file, const std::string& prefix,
             models::ParameterSet& out) {
  for (const auto& kv : node) {
    std::string key = prefix.empty() ? kv.first.as<std::string>()
                                     : prefix + "." + kv.first.as<std::string>();
    const YAML::Node& v = kv.second;
    if (v.IsMap() && v["value"].IsDefined()) {
      Section leaf(v, file, key);
      double value = leaf.number("value", std::nullopt, -1e300, 1e300);
      const std::string unit = leaf.string("unit", std::nullopt);
      const std::string source = leaf.string("source", std::nullopt);
      leaf.finish();
      out.set(key, value, location(file, v["value"].Mark()), unit, source);
    } else if (v.IsMap()) {
      flatten(v, file, key, out);
    } else {
      throw ConfigError(location(file, kv.first.Mark()) + ": parameter '" + key +
                        "': expected {value: <number>, unit: <text>, source: <text>} "
                        "or a map of parameters");
    }
  }
}

// The solver keys that some methods read and the others ignore.
const std::map<std::string, std::vector<std::string>>& method_keys() {
  static const std::vector<std::string> cvode{"cvode_bdf", "cvode_adams"}, bdf{"cvode_bdf"},
      implicit{"cvode_bdf", "linearly_implicit_euler"}, lie{"linearly_implicit_euler"};
  static const std::map<std::string, std::vector<std::string>> keys{
      {"rtol", cvode},        {"atol", cvode},           {"max_order", cvode},
      {"max_steps", cvode},   {"restart_events", cvode}, {"input_restart_threshold", cvode},
      {"linear_solver", bdf}, {"jacobian_max_age", bdf}, {"jacobian", implicit},
      {"jacobian_learn", implicit}, {"jacobian_check_every", implicit}, {"jacobian_refresh", lie}};
  return keys;
}

// A key written in `s` that none of `methods` reads does nothing: a warning, not silence.
void warn_unread_solver_keys(const Section& s, const std::set<std::string>& methods, std::vector<std::string>& warnings) {
  for (const auto& [key, readers] : method_keys()) {
    if (!s.has(key.c_str())) continue;
    if (std::any_of(readers.begin(), readers.end(), [&](const std::string& m) { return methods.count(m) > 0; })) continue;
    warnings.push_back(s.where(key.c_str()) + ": '" + s.key_path(key.c_str()) + "' does nothing under " +
                       join({methods.begin(), methods.end()}) + "; it is read by " + join(readers));
  }
}

// solver: or partitions.<name>: (over the solver: defaults). Every error
// names the section and key: 'partitions.cyl1.rtol'.
solvers::SolverSettings read_solver(Section s, const solvers::SolverSettings& defaults, double communication_step_s) {
  solvers::SolverSettings out = defaults;
  out.method = s.choice("method", defaults.method);
  out.step_s = s.number("step_s", defaults.step_s);
  if (out.step_s > communication_step_s * (1 + 1e-12))
    s.fail("step_s", "is " + exact(out.step_s) + " s, longer than executive.communication_step_s (" +
                         exact(communication_step_s) + " s)");
  out.rtol = s.number("rtol", defaults.rtol);
  out.atol = s.number("atol", defaults.atol);
  out.max_order = static_cast<int>(s.integer("max_order", defaults.max_order));
  if (out.method == "cvode_bdf" && out.max_order > 5) s.fail("max_order", "is above 5, CVODE's highest BDF order");
  out.max_steps = s.integer("max_steps", defaults.max_steps);
  out.jacobian_refresh = s.integer("jacobian_refresh", defaults.jacobian_refresh);
  out.jacobian.grouped = s.choice("jacobian", defaults.jacobian.grouped ? "grouped" : "dense") == "grouped";
  out.jacobian.learn = s.integer("jacobian_learn", defaults.jacobian.learn);
  out.jacobian.check_every = s.integer("jacobian_check_every", defaults.jacobian.check_every);
  out.jacobian_max_age = s.integer("jacobian_max_age", defaults.jacobian_max_age);
  out.linear_solver = s.choice("linear_solver", defaults.linear_solver);
  out.input_restart_threshold = s.number("input_restart_threshold", defaults.input_restart_threshold);
  out.restart_every_event = s.choice("restart_events", defaults.restart_every_event ? "all" : "jumps") == "all";
  s.finish();
  return out;
}

// executive.workers: [{cpu: N, partitions: [names]}], each partition in
// exactly one worker, no CPU twice, each list in executive.order.
void read_workers(RunConfig& c, executive::RtRequest rt, const YAML::Node& node, const std::string& where,
                  const std::shared_ptr<const Origins>& origins, const std::vector<std::string>& order) {
  auto& workers = c.executive.workers;
  auto index_of = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(order.begin(), order.end(), name) - order.begin());
  };
  if (!node.IsDefined() || node.IsNull()) {
    workers.push_back(executive::one_worker_for_all(order.size(), rt));
    return;
  }
  if (!node.IsSequence() || node.size() == 0)
    throw ConfigError(where + ": 'executive.workers': expected a list of {cpu: N, partitions: [names]}");
  std::vector<std::string> owner(order.size());
  std::vector<long> cpus_used;
  for (std::size_t w = 0; w < node.size(); ++w) {
    Section ws(node[w], c.file, "executive.workers[" + std::to_string(w) + "]", origins);
    long cpu = ws.integer("cpu", -1, -1, 1023);
    if (const std::string why = executive::unusable_cpu_reason(static_cast<int>(cpu)); !why.empty())
      ws.fail("cpu", why);
    if (cpu >= 0 && std::count(cpus_used.begin(), cpus_used.end(), cpu))
      ws.fail("cpu", "CPU " + std::to_string(cpu) + " already has a worker: workers spin while they wait for "
                     "each other, so two on one CPU would stall; put both lists in one worker");
    cpus_used.push_back(cpu);
    rt.core = static_cast<int>(cpu);
    executive::WorkerSetup setup{rt, {}};
    const std::string list_where = ws.where("partitions");
    for (const auto& name : ws.string_list("partitions")) {
      std::size_t i = index_of(name);
      if (i == order.size()) throw ConfigError(list_where + ": '" + ws.key_path("partitions") + "': no partition called '" + name + "'");
      if (!owner[i].empty())
        throw ConfigError(list_where + ": '" + ws.key_path("partitions") + "': partition '" + name +
                          "' is already mapped to " + owner[i]);
      if (!setup.partitions.empty() && i < setup.partitions.back())
        throw ConfigError(list_where + ": '" + ws.key_path("partitions") + "': '" + name +
                          "' comes before '" + order[setup.partitions.back()] +
                          "' in executive.order, so it must come before it here too");
      owner[i] = "executive.workers[" + std::to_string(w) + "]";
      setup.partitions.push_back(i);
    }
    ws.finish();
    workers.push_back(setup);
  }
  for (std::size_t i = 0; i < order.size(); ++i)
    if (owner[i].empty())
      throw ConfigError(where + ": 'executive.workers': partition '" + order[i] + "' is mapped to no worker");
}

}  // namespace

models::ParameterSet load_parameters(const std::string& path) {
  YAML::Node root = load_yaml_file(path);
  models::ParameterSet params(path);
  if (!root.IsMap()) throw ConfigError(path + ": expected a map of parameters");
  flatten(root, path, "", params);
  return params;
}

// Applies each "a.b.c=value" given on the command line to the loaded tree,
// before the schema reads it: the value is checked like one written in the
// file, and its errors name the option.
YAML::Node with_settings(YAML::Node root, const std::vector<Assignment>& settings, Origins& origins) {
  for (const Assignment& a : settings) {
    const std::string& s = a.key_value;
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError(a.option + ": expected KEY=VALUE with a dotted key, e.g. executive.coupling=strict");
    const std::string key = s.substr(0, eq);
    YAML::Node value;
    try {
      value = a.text ? YAML::Node(s.substr(eq + 1)) : YAML::Load(s.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw ConfigError(a.option + ": the value is not YAML: " + e.msg);
    }
    YAML::Node node = root;
    std::size_t from = 0;
    // An input's name has a dot of its own (inputs.lag1.u): after inputs.
    // the rest of the key is one name.
    const auto last = key.rfind("inputs.", 0) == 0 ? std::string("inputs.").size() - 1 : std::string::npos;
    for (std::size_t dot; (dot = key.find('.', from)) != std::string::npos && (last == std::string::npos || dot <= last);
         from = dot + 1) {
      const std::string part = key.substr(from, dot - from);
      if (!node[part] || !node[part].IsMap()) node[part] = YAML::Node(YAML::NodeType::Map);
      node.reset(node[part]);  // rebind, not assign (yaml-cpp)
    }
    node[key.substr(from)] = value;
    origins[key] = a.option;
  }
  return root;
}

namespace {

// A file of the ECU side given to `hilsim run` (no model: section, the keys
// of a scenario, campaign or ECU calibration): what it is and what runs it.
void refuse_other_kinds(const YAML::Node& root, const std::string& path) {
  if (!root.IsMap() || root["model"]) return;
  struct Kind {
    const char* key;
    const char* what;
    std::string how;
  };
  const Kind kinds[] = {{"simulator", "a closed-loop scenario", "ecu-stub scenario " + path},
                        {"scenarios", "a campaign", "ecu-stub campaign " + path},
                        {"watchdog_ms", "an ECU calibration", "ecu-stub ecu --calibration " + path}};
  for (const Kind& k : kinds)
    if (root[k.key])
      throw ConfigError(path + ": this is " + k.what + " (it has '" + k.key + ":'), not a simulator configuration; run it "
                        "with `" + k.how + "`. `hilsim run` takes a file with a 'model:' section, such as "
                        "configs/engine_2500rpm.yaml");
}

// Every section a plugin owns is read by it; `all_sections` refuses any
// other top-level key.
// a/b/../c/ as a/c: the form paths are printed and joined in (no "//" in the report's file names).
std::string normal(const std::string& path) {
  fs::path p = fs::path(path).lexically_normal();
  if (!p.has_filename() && p.has_relative_path()) p = p.parent_path();
  return p.string();
}

RunConfig load(const std::string& given_path, const Overrides& ov, const std::vector<PluginSetup*>& plugins,
               bool all_sections) {
  const std::string path = normal(given_path);
  RunConfig c;
  c.file = path;
  auto origins = std::make_shared<Origins>();
  YAML::Node root = load_yaml_file(path);
  refuse_other_kinds(root, path);
  root = with_settings(root, ov.settings, *origins);
  Section top(root, path, "", origins);
  executive::ExecutiveSettings& ex_settings = c.executive;

  Section run = top.section(kRun);
  // Read every key even when overridden, so a typo is still caught.
  c.duration_s = run.number("duration_s");
  if (ov.duration_s) {  // from here on the option is to blame, not the file
    (*origins)["run.duration_s"] = "--duration " + exact(*ov.duration_s);
    c.duration_s = run.number_given("duration_s", *ov.duration_s);
  }
  const executive::Mode mode = executive::mode_named(run.choice("mode"));
  ex_settings.mode = ov.mode ? *ov.mode : mode;
  ex_settings.realtime_factor = run.number("realtime_factor");
  if (ov.realtime_factor) ex_settings.realtime_factor = *ov.realtime_factor;
  // Written in the file, a path is the file's (like every path in it); the
  // default and --out are the working folder's.
  c.output_dir = run.path("output_dir");
  if (c.output_dir.empty()) c.output_dir = "runs/" + fs::path(path).stem().string();
  if (ov.output_dir) c.output_dir = *ov.output_dir;
  c.output_dir = normal(c.output_dir);
  c.initial_state = run.path("initial_state");
  c.initial_state_where = run.where("initial_state");
  run.finish();

  Section model = top.section(kModel);
  c.model_name = model.choice("name");
  const bool system = c.model_name == "system";
  c.parameters_file = model.input_file("parameters", system ? std::optional<std::string>("") : std::nullopt);
  c.layout = model.choice("layout");
  std::string model_where = model.where("name");
  std::optional<models::Model> built;
  if (system) built = read_system_model(model);
  model.finish();

  Section ex = top.section(kExecutive);
  c.communication_step_s = ex.number("communication_step_s");
  c.coupling = ex.choice("coupling") == "strict" ? executive::Coupling::strict : executive::Coupling::relaxed;
  c.input_hold = ex.choice("input_hold") == "first" ? executive::InputHold::first : executive::InputHold::zero;
  c.priority = static_cast<int>(ex.integer("priority"));
  const bool lock_memory = ex.boolean("lock_memory");
  const std::string clock = ex.choice("clock");
  c.clock = clock == "tsc"         ? executive::ClockChoice::tsc
            : clock == "monotonic" ? executive::ClockChoice::monotonic
                                   : executive::ClockChoice::automatic;
  const std::string pacing = ex.choice("pacing");
  ex_settings.pacing = pacing == "spin"     ? executive::Pacing::spin
                       : pacing == "hybrid" ? executive::Pacing::hybrid
                                            : executive::Pacing::sleep;
  ex_settings.spin_margin_ns = std::llround(ex.number("spin_margin_us") * 1e3);
  ex_settings.cpu_latency_us = static_cast<int>(ex.integer("cpu_latency_us"));
  const std::string policy = ex.choice("overrun_policy");
  ex_settings.overrun_policy = policy == "skip"         ? executive::OverrunPolicy::skip
                               : policy == "stop_after" ? executive::OverrunPolicy::stop_after
                                                        : executive::OverrunPolicy::continue_late;
  const bool needs_n = ex_settings.overrun_policy == executive::OverrunPolicy::stop_after;
  // With stop_after it is required and at least 1; without, it is unused.
  ex_settings.stop_after_n = static_cast<std::uint64_t>(
      needs_n ? ex.integer("stop_after_n", std::nullopt, 1, 1'000'000'000) : ex.integer("stop_after_n"));
  YAML::Node workers_node = ex.raw("workers");
  std::string workers_where = ex.where("workers");
  std::vector<std::string> order = ex.string_list("order");
  std::string order_where = ex.where("order");
  ex.finish();

  solvers::SolverSettings defaults =
      read_solver(top.section(kSolver), solvers::SolverSettings{}, c.communication_step_s);

  // Build the model now: partition names are known only from the assembly.
  models::Model m;
  try {
    m = built ? std::move(*built) : models::make_model(c.model_name, load_parameters(c.parameters_file));
    c.assembly = models::assemble(m, c.layout == "monolithic"
                                         ? models::single_partition(m, "monolithic")
                                         : models::partitioned(m));
  } catch (const models::ParameterError& e) {
    throw ConfigError(e.what());
  } catch (const models::AssemblyError& e) {
    throw ConfigError(model_where + ": model '" + c.model_name + "': " + e.what());
  }

  if (order.empty()) {
    for (const auto& p : c.assembly.partitions) order.push_back(p.name);
  } else {
    for (const auto& name : order)
      if (c.assembly.partition_index(name) == models::npos)
        throw ConfigError(order_where + ": 'executive.order': no partition called '" + name + "'");
    for (const auto& p : c.assembly.partitions)
      if (std::count(order.begin(), order.end(), p.name) != 1)
        throw ConfigError(order_where + ": 'executive.order': partition '" + p.name +
                          "' must appear exactly once");
  }

  Section parts = top.section(kPartitions);
  for (const auto& name : order) {
    parts.allow(name);
    c.partitions.push_back(
        {name, parts.has(name.c_str())
                   ? read_solver(parts.section(name.c_str(), kSolver), defaults, c.communication_step_s)
                   : defaults});
  }
  parts.finish();  // unknown partition names
  std::set<std::string> methods;
  for (const auto& p : c.partitions) {
    methods.insert(p.solver.method);
    if (parts.has(p.name.c_str()))
      warn_unread_solver_keys(parts.section(p.name.c_str(), kSolver), {p.solver.method}, c.warnings);
  }
  warn_unread_solver_keys(top.section(kSolver), methods, c.warnings);

  read_workers(c, {-1, c.priority, lock_memory}, workers_node, workers_where, top.origins(), order);

  Section inputs = top.section(kInputs);
  for (const auto& ext : c.assembly.externals) {
    double v = inputs.number(ext.name.c_str(), ext.start, -1e12, 1e12);
    c.inputs.push_back({ext.name, v});
  }
  inputs.finish();

  for (PluginSetup* p : plugins) {
    Section s = top.section(p->keys());
    p->read(s, c);
    s.finish();
    for (std::string& w : p->warnings()) c.warnings.push_back(std::move(w));
  }
  if (all_sections) top.finish();

  const double ratio = c.duration_s / c.communication_step_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
    throw ConfigError(run.where("duration_s") + ": 'run.duration_s' (" + exact(c.duration_s) +
                      " s) is not a whole number of communication steps (" +
                      exact(c.communication_step_s) + " s)");
  ex_settings.steps = std::llround(c.duration_s / c.communication_step_s);
  return c;
}

}  // namespace

RunConfig load_run_config(const std::string& path, const Overrides& overrides, const std::vector<PluginSetup*>& plugins) {
  return load(path, overrides, plugins, true);
}

RunConfig load_core_config(const std::string& path, const Overrides& overrides) {
  return load(path, overrides, {}, false);
}

}  // namespace hilsim::config

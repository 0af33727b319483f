#include "hilsim/config/run_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "hilsim/executive/rt_thread.hpp"
#include "hilsim/solvers/integrator.hpp"

namespace hilsim::config {

namespace fs = std::filesystem;

std::int64_t RunConfig::steps() const {
  return std::llround(duration_s / communication_step_s);
}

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
      leaf.string("unit", std::nullopt);
      leaf.string("source", std::nullopt);
      leaf.finish();
      out.set(key, value, location(file, v["value"].Mark()));
    } else if (v.IsMap()) {
      flatten(v, file, key, out);
    } else {
      throw ConfigError(location(file, kv.first.Mark()) + ": parameter '" + key +
                        "': expected {value: <number>, unit: <text>, source: <text>} "
                        "or a map of parameters");
    }
  }
}

// solver: or partitions.<name>: (over the solver: defaults). Every error
// names the section and key: 'partitions.cyl1.rtol'.
solvers::SolverSettings read_solver(Section s, const solvers::SolverSettings& defaults, double communication_step_s) {
  solvers::SolverSettings out = defaults;
  out.method = s.choice("method", defaults.method, solvers::known_methods());
  out.step_s = s.number("step_s", defaults.step_s, 1e-9, 10.0);
  if (out.step_s > communication_step_s * (1 + 1e-12)) {
    std::ostringstream msg;
    msg << "is " << out.step_s << " s, longer than executive.communication_step_s (" << communication_step_s
        << " s)";
    s.fail("step_s", msg.str());
  }
  out.rtol = s.number("rtol", defaults.rtol, 1e-14, 1.0);
  out.atol = s.number("atol", defaults.atol, 1e-20, 1e6);
  out.max_order = static_cast<int>(s.integer("max_order", defaults.max_order, 0, 12));
  if (out.method == "cvode_bdf" && out.max_order > 5) s.fail("max_order", "is above 5, CVODE's highest BDF order");
  out.max_steps = s.integer("max_steps", defaults.max_steps, 1, 1'000'000'000);
  out.jacobian_refresh = s.integer("jacobian_refresh", defaults.jacobian_refresh, 1, 1'000'000'000);
  s.finish();
  return out;
}

// executive.workers: [{cpu: N, partitions: [names]}], each partition in
// exactly one worker, no CPU twice, each list in executive.order.
void read_workers(RunConfig& c, const YAML::Node& node, const std::string& where,
                  const std::shared_ptr<const Origins>& origins,
                  const std::vector<std::string>& order) {
  auto index_of = [&](const std::string& name) {
    return static_cast<std::size_t>(std::find(order.begin(), order.end(), name) - order.begin());
  };
  if (!node.IsDefined() || node.IsNull()) {
    c.workers.push_back(executive::one_worker_for_all(order.size(), {-1, c.priority, c.lock_memory}));
    return;
  }
  if (!node.IsSequence() || node.size() == 0)
    throw ConfigError(where + ": 'executive.workers': expected a list of {cpu: N, partitions: [names]}");
  const long cpus = executive::usable_cpu_count();
  std::vector<std::string> owner(order.size());
  std::vector<long> cpus_used;
  for (std::size_t w = 0; w < node.size(); ++w) {
    Section ws(node[w], c.file, "executive.workers[" + std::to_string(w) + "]", origins);
    long cpu = ws.integer("cpu", -1, -1, 1023);
    if (cpu >= cpus)
      ws.fail("cpu", "CPU " + std::to_string(cpu) + " does not exist here (this process may use " +
                         std::to_string(cpus) + " CPUs: 0.." + std::to_string(cpus - 1) + ", or -1 for no pinning)");
    if (cpu >= 0 && std::count(cpus_used.begin(), cpus_used.end(), cpu))
      ws.fail("cpu", "CPU " + std::to_string(cpu) + " already has a worker: workers spin while they wait for "
                     "each other, so two on one CPU would stall; put both lists in one worker");
    cpus_used.push_back(cpu);
    executive::WorkerSetup setup{{static_cast<int>(cpu), c.priority, c.lock_memory}, {}};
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
    c.workers.push_back(setup);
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

// Applies each "a.b.c=value" of --set to the loaded tree, before the
// schema reads it: the value is checked like one written in the file.
YAML::Node with_settings(YAML::Node root, const std::vector<std::string>& settings, Origins& origins) {
  for (const std::string& s : settings) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
      throw ConfigError("--set '" + s + "': expected KEY=VALUE with a dotted key, e.g. executive.coupling=strict");
    const std::string key = s.substr(0, eq);
    YAML::Node value;
    try {
      value = YAML::Load(s.substr(eq + 1));
    } catch (const YAML::Exception& e) {
      throw ConfigError("--set '" + s + "': the value is not YAML: " + e.msg);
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
    origins[key] = "--set " + s;
  }
  return root;
}

RunConfig load_run_config(const std::string& path, const Overrides& ov) {
  RunConfig c;
  c.file = path;
  auto origins = std::make_shared<Origins>();
  YAML::Node root = with_settings(load_yaml_file(path), ov.settings, *origins);
  if (ov.duration_s) (*origins)["run.duration_s"] = "--duration " + exact(*ov.duration_s);
  Section top(root, path, "", origins);

  Section run = top.section("run");
  // Read every key even when overridden, so a typo is still caught.
  c.duration_s = run.number("duration_s", 3.0, 1e-6, 1e6);
  if (ov.duration_s) c.duration_s = *ov.duration_s;
  std::string mode = run.choice("mode", "realtime", {"realtime", "afap"});
  c.mode = ov.mode ? *ov.mode : (mode == "afap" ? executive::Mode::afap : executive::Mode::realtime);
  c.realtime_factor = run.number("realtime_factor", 1.0, 1e-3, 1e3);
  if (ov.realtime_factor) c.realtime_factor = *ov.realtime_factor;
  // Written in the file, a path is the file's (like every path in it); the
  // default and --out are the working folder's.
  const std::string out_rel = run.string("output_dir", "");
  c.output_dir = out_rel.empty() ? "runs/" + fs::path(path).stem().string()
                                 : (fs::path(path).parent_path() / out_rel).lexically_normal().string();
  if (ov.output_dir) c.output_dir = *ov.output_dir;
  run.finish();

  Section model = top.section("model");
  c.model_name = model.choice("name", std::nullopt, models::known_models());
  std::string params_rel = model.string("parameters", std::nullopt);
  c.parameters_file = (fs::path(path).parent_path() / params_rel).lexically_normal().string();
  if (!fs::is_regular_file(c.parameters_file))
    model.fail("parameters", "file '" + c.parameters_file + "' does not exist");
  c.layout = model.choice("layout", "partitioned", {"partitioned", "monolithic"});
  std::string model_where = model.where("name");
  model.finish();

  Section ex = top.section("executive");
  c.communication_step_s = ex.number("communication_step_s", 1e-3, 1e-6, 1.0);
  c.coupling = ex.choice("coupling", "relaxed", {"strict", "relaxed"}) == "strict"
                   ? executive::Coupling::strict
                   : executive::Coupling::relaxed;
  c.priority = static_cast<int>(ex.integer("priority", 80, 0, 99));
  c.lock_memory = ex.boolean("lock_memory", true);
  const std::string pacing = ex.choice("pacing", "sleep", {"sleep", "spin", "hybrid"});
  c.pacing = pacing == "spin" ? executive::Pacing::spin
             : pacing == "hybrid" ? executive::Pacing::hybrid
                                  : executive::Pacing::sleep;
  c.spin_margin_us = ex.number("spin_margin_us", kDefaultSpinMarginUs, 0.0, 1e6);
  // The kernel's limit for a PM QoS CPU latency request is an s32 of us.
  c.cpu_latency_us = static_cast<int>(ex.integer("cpu_latency_us", 0, -1, 2'000'000'000));
  const std::string policy = ex.choice("overrun_policy", "continue", {"continue", "skip", "stop_after"});
  c.overrun_policy = policy == "skip"         ? executive::OverrunPolicy::skip
                     : policy == "stop_after" ? executive::OverrunPolicy::stop_after
                                              : executive::OverrunPolicy::continue_late;
  const bool needs_n = c.overrun_policy == executive::OverrunPolicy::stop_after;
  c.stop_after_n = ex.integer("stop_after_n", needs_n ? std::nullopt : std::optional<long>(0), needs_n ? 1 : 0,
                              1'000'000'000);
  YAML::Node workers_node = ex.raw("workers");
  std::string workers_where = ex.where("workers");
  std::vector<std::string> order = ex.string_list("order");
  std::string order_where = ex.where("order");
  ex.finish();

  solvers::SolverSettings defaults =
      read_solver(top.section("solver"), solvers::SolverSettings{}, c.communication_step_s);

  // Build the model now: partition names are known only from the assembly.
  models::Model m;
  try {
    m = models::make_model(c.model_name, load_parameters(c.parameters_file));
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

  Section parts = top.section("partitions");
  for (const auto& name : order) {
    parts.allow(name);
    c.partitions.push_back(
        {name, parts.has(name.c_str()) ? read_solver(parts.section(name.c_str()), defaults, c.communication_step_s)
                                       : defaults});
  }
  parts.finish();  // unknown partition names

  read_workers(c, workers_node, workers_where, top.origins(), order);

  Section inputs = top.section("inputs");
  for (const auto& ext : c.assembly.externals) {
    double v = inputs.number(ext.name.c_str(), std::nullopt, -1e12, 1e12);
    c.inputs.push_back({ext.name, v});
  }
  inputs.finish();

  Section can = top.section("can");
  c.can_enabled = can.boolean("enabled", false);
  c.can_interface = can.string("interface", "vcan0");
  if (ov.can_interface) c.can_interface = *ov.can_interface;
  const std::string bindings = can.string("bindings", c.can_enabled ? std::nullopt : std::optional<std::string>(""));
  if (!bindings.empty()) c.can_bindings_file = (fs::path(path).parent_path() / bindings).lexically_normal().string();
  c.can_cpu = static_cast<int>(can.integer("cpu", -1, -1, 4095));
  c.can_priority = static_cast<int>(can.integer("priority", std::max(c.priority - 1, 0), 0, 99));
  c.can_queue_ticks = can.integer("queue_ticks", 256, 2, 1 << 20);
  can.finish();

  Section log = top.section("logging");
  c.log_enabled = log.boolean("enabled", true);
  c.log_url = log.string("url", "");
  c.log_ring_capacity = log.integer("ring_capacity", 8192, 1, 1 << 24);
  c.log_drain_period_s = log.number("drain_period_s", 0.01, 1e-4, 10.0);
  c.log_every = log.integer("every_n_steps", 1, 1, 1'000'000'000);
  c.log_cpu = static_cast<int>(log.integer("cpu", -1, -1, 4095));
  c.log_priority = static_cast<int>(log.integer("priority", 0, 0, 99));
  {
    Section every = log.section("every");
    // The channel names are checked by the logger, which knows them.
    for (const auto& kv : every.node()) {
      const std::string channel = kv.first.as<std::string>();
      c.log_channel_every.push_back({channel, every.integer(channel.c_str(), std::nullopt, 1, 1'000'000'000),
                                     every.where(channel.c_str())});
    }
    every.finish();
  }
  log.finish();

  Section trace = top.section("trace");
  c.trace_every = trace.integer("every_n_steps", 1, 1, 1'000'000'000);
  c.trace_start_s = trace.number("start_s", 0.0, 0.0, 1e6);
  trace.finish();
  top.finish();

  const double ratio = c.duration_s / c.communication_step_s;
  if (std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
    throw ConfigError(run.where("duration_s") + ": 'run.duration_s' (" + exact(c.duration_s) +
                      " s) is not a whole number of communication steps (" +
                      exact(c.communication_step_s) + " s)");
  return c;
}

}  // namespace hilsim::config

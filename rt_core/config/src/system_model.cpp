#include "system_model.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

#include "hilsim/fmu/fmu.hpp"
#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::config {

namespace {

// The built-in parts a system may use, each from its parameters.
std::shared_ptr<const models::Subsystem> built_in(Section& c, const std::string& name, const std::string& part) {
  Section p = c.section("parameters");
  std::shared_ptr<const models::Subsystem> s;
  if (part == "first_order_lag")
    s = std::make_shared<models::FirstOrderLag>(name, p.number("tau_s", std::nullopt, 1e-6, 1e6),
                                                p.number("y0", 0.0, -1e9, 1e9));
  p.finish();
  return s;
}

const std::vector<std::string> kParts{"first_order_lag"};

std::vector<std::string> names_of(std::span<const models::Port> ports) {
  std::vector<std::string> out;
  for (const auto& p : ports) out.push_back(p.name);
  return out;
}

}  // namespace

models::Model read_system_model(Section& model) {
  models::Model m;
  const YAML::Node components = model.raw("components");
  const std::string components_where = model.where("components");
  if (!components.IsDefined() || !components.IsSequence() || components.size() == 0)
    throw ConfigError(components_where + ": 'model.components': expected a list of {name: N, fmu: FILE} or "
                      "{name: N, part: " + join(kParts) + "}, each with optional parameters: {name: value}");
  std::vector<std::string> names;
  std::map<std::string, std::shared_ptr<const fmu::Fmu>> fmus;  // by component name: why a variable is no port
  for (std::size_t i = 0; i < components.size(); ++i) {
    Section c(components[i], model.file(), "model.components[" + std::to_string(i) + "]", model.origins());
    const std::string name = c.string("name", std::nullopt);
    if (name.empty() || name.find_first_of("./ ") != std::string::npos)
      c.fail("name", "'" + name + "' is not a component name (no '.', '/' or spaces)");
    if (std::count(names.begin(), names.end(), name)) c.fail("name", "a second component called '" + name + "'");
    names.push_back(name);
    const bool is_fmu = c.has("fmu");
    if (is_fmu == c.has("part")) c.fail(nullptr, "give either fmu: FILE or part: " + join(kParts) + " (not both)");
    if (is_fmu) {
      // The FMU's path is the config's, like every path in it.
      const std::string rel = c.string("fmu", std::nullopt);
      const std::string path = (std::filesystem::path(model.file()).parent_path() / rel).lexically_normal().string();
      std::shared_ptr<fmu::Fmu> opened;
      try {
        opened = fmu::Fmu::open(path);
      } catch (const fmu::FmuError& e) {
        c.fail("fmu", e.what());
      }
      fmu::InstanceOptions options;
      options.states_as_outputs = c.boolean("states_as_outputs", false);
      // Start values by variable name, each read for its variable's type here, where its line is known.
      Section p = c.section("parameters");
      for (const auto& kv : p.node()) {
        const std::string var = kv.first.as<std::string>();
        const YAML::Node value = p.raw(var.c_str());
        if (!value.IsScalar())
          p.fail(var.c_str(), "expected a start value: a number, true or false, a string, or a Binary's hex digits");
        fmu::Value read;
        if (const std::string problem = fmu::read_start_value(opened->description(), var, value.Scalar(), read);
            !problem.empty())
          p.fail(var.c_str(), path + ": " + problem);
        options.start_values[var] = value.Scalar();
      }
      p.finish();
      try {
        m.components.push_back(fmu::instantiate(opened, name, options));
      } catch (const fmu::FmuError& e) {
        c.fail("fmu", e.what());
      }
      fmus[name] = opened;
    } else {
      m.components.push_back(built_in(c, name, c.choice("part", std::nullopt, kParts)));
    }
    c.finish();
  }
  auto component = [&](const std::string& n) -> const models::Subsystem* {
    for (const auto& s : m.components)
      if (s->name() == n) return s.get();
    return nullptr;
  };

  // connections: [[from.output, to.input], ...]; a third element `sample`
  // passes a rate output's sample instead of its step mean (models::Connection).
  const YAML::Node connections = model.raw("connections");
  const std::string connections_where = model.where("connections");
  const bool any = connections.IsDefined() && !connections.IsNull();
  if (any && !connections.IsSequence())
    throw ConfigError(connections_where + ": 'model.connections': expected a list of [component.output, component.input]");
  for (std::size_t i = 0; any && i < connections.size(); ++i) {
    const YAML::Node pair = connections[i];
    const std::string where = location(model.file(), pair.Mark());
    const std::string key = "model.connections[" + std::to_string(i) + "]";
    const bool sample = pair.IsSequence() && pair.size() == 3 && pair[2].IsScalar() && pair[2].Scalar() == "sample";
    if (!pair.IsSequence() || (pair.size() != 2 && !sample) || !pair[0].IsScalar() || !pair[1].IsScalar())
      throw ConfigError(where + ": '" + key + "': expected [component.output, component.input] or "
                        "[component.output, component.input, sample]");
    std::string end[2] = {pair[0].Scalar(), pair[1].Scalar()};
    std::string unit[2];
    for (int k = 0; k < 2; ++k) {
      const std::string& text = end[k];
      const auto dot = text.find('.');
      const models::Subsystem* s = dot == std::string::npos ? nullptr : component(text.substr(0, dot));
      if (!s)
        throw ConfigError(where + ": '" + key + "': '" + text + "' names no component's port (component.port)" +
                          did_you_mean(text.substr(0, dot), names) + "; components: " + join(names));
      const std::string port = text.substr(dot + 1);
      const auto ports = k == 0 ? s->outputs() : s->inputs();
      const std::size_t at = models::find_port(ports, port);
      // An FMU's input or output that is no port says why (a String, an array).
      if (const auto f = fmus.find(std::string(s->name())); at == models::npos && f != fmus.end()) {
        const fmu::ModelDescription& md = f->second->description();
        const std::size_t v = md.find(port);
        const fmu::Causality wanted = k == 0 ? fmu::Causality::output : fmu::Causality::input;
        if (v != fmu::npos && md.variables[v].causality == wanted)
          throw ConfigError(where + ": '" + key + "': component '" + std::string(s->name()) + "' cannot connect its " +
                            fmu::to_string(wanted) + " '" + port + "': it is " + fmu::why_no_port(md.variables[v]));
      }
      if (at == models::npos) {
        const auto other = k == 0 ? s->inputs() : s->outputs();
        const std::string wrong = models::find_port(other, port) != models::npos
                                      ? " ('" + port + "' is an " + (k == 0 ? "input" : "output") + ": a connection runs from an output to an input)"
                                      : did_you_mean(port, names_of(ports));
        throw ConfigError(where + ": '" + key + "': component '" + std::string(s->name()) + "' has no " +
                          (k == 0 ? "output" : "input") + " '" + port + "'" + wrong + "; its " +
                          (k == 0 ? "outputs" : "inputs") + ": " + join(names_of(ports)));
      }
      unit[k] = ports[at].unit;
    }
    if (unit[0] != unit[1])
      throw ConfigError(where + ": '" + key + "': '" + end[0] + "' is in " + unit[0] + " but '" + end[1] + "' is in " +
                        unit[1] + ": connect ports of one unit");
    m.connections.push_back({end[0], end[1], sample});
  }

  // partitions: {name: [components]}; absent: one per component.
  Section groups = model.section("partitions");
  for (const auto& kv : groups.node()) {
    const std::string partition = kv.first.as<std::string>();
    const std::vector<std::string> members = groups.string_list(partition.c_str());
    for (const auto& member : members)
      if (!component(member))
        groups.fail(partition.c_str(), "no component called '" + member + "'" + did_you_mean(member, names));
    m.partitions[partition] = members;
  }
  groups.finish();
  return m;
}

}  // namespace hilsim::config

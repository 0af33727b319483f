#include "hilsim/fmu_export/exported_part.hpp"

#include <optional>
#include <set>
#include <stdexcept>

namespace hilsim::fmu_export {

namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// The unit of d/dt of a quantity in `unit`.
std::string per_second(const std::string& unit) { return unit == "1" ? "1/s" : unit + "/s"; }

}  // namespace

std::vector<std::string> ExportedPart::partitions_of(const std::string& model, const models::ParameterSet& parameters) {
  std::vector<std::string> names;
  for (const auto& [name, members] : models::partitioned(models::make_model(model, parameters))) names.push_back(name);
  return names;
}

ExportedPart::ExportedPart(const PartSpec& spec) : model_(models::make_model(spec.model, spec.parameters)) {
  // What feeds each input in the whole model at t = 0: the monolithic
  // assembly's outputs at its initial state, with the given external inputs.
  const models::Assembly whole = models::assemble(model_, models::single_partition(model_, spec.model));
  const models::Subsystem& mono = *whole.partitions.front().system;
  std::vector<double> x0(mono.num_states()), u0(mono.num_inputs()), y0(mono.num_outputs());
  mono.initial_state(x0);
  // An input's given start, else its port's (a fault input's healthy value), else 0.
  auto given = [&](const models::Port& p) {
    const auto it = spec.input_starts.find(p.name);
    return it != spec.input_starts.end() ? std::optional<double>(it->second) : p.start;
  };
  for (std::size_t j = 0; j < u0.size(); ++j) u0[j] = given(mono.inputs()[j]).value_or(0.0);
  mono.outputs(0.0, x0, u0, y0);
  auto fed = [&](const std::string& input) -> std::optional<double> {
    for (const models::Connection& c : model_.connections)
      if (c.to == input)
        if (const std::size_t k = models::find_port(mono.outputs(), c.from); k != models::npos) return y0[k];
    return std::nullopt;
  };

  std::size_t members = model_.components.size();
  if (spec.partition.empty()) {
    system_ = whole.partitions.front().system;
  } else {
    const models::Grouping grouping = models::partitioned(model_);
    const models::Assembly parted = models::assemble(model_, grouping);
    const std::size_t i = parted.partition_index(spec.partition);
    if (i == models::npos) {
      std::vector<std::string> names;
      for (const auto& p : parted.partitions) names.push_back(p.name);
      throw models::AssemblyError("model '" + spec.model + "' has no partition '" + spec.partition +
                                  "'; its partitions: " + join(names));
    }
    system_ = parted.partitions[i].system;
    members = grouping.at(spec.partition).size();
    if (members == 1) prefix_ = grouping.at(spec.partition).front() + ".";
  }
  const models::Subsystem& s = *system_;
  for (const auto& [name, start] : spec.input_starts)
    if (models::find_port(s.inputs(), name) == models::npos && models::find_port(mono.inputs(), name) == models::npos)
      throw std::invalid_argument("input start '" + name + "': the model has no such input");

  std::uint32_t vr = 0;
  variables_.push_back({"time", "s", "simulated time", Kind::time, vr++, 0});
  std::size_t k = 0;
  const models::ParameterDeclarations declared = models::model_parameters(spec.model);
  for (const auto& [key, e] : spec.parameters.entries()) {  // every value the model read, defaults too
    Variable v{parameter_prefix + key, e.unit, e.source, Kind::parameter, vr++, k++, e.value};
    if (const auto* d = declared.find(key)) v.min = d->spec.min, v.max = d->spec.max;
    variables_.push_back(v);
  }
  num_parameters_ = k;
  for (std::size_t i = 0; i < s.num_states(); ++i) {
    const models::Port& p = s.states()[i];
    Variable v{state_prefix + variable_name(p.name), p.unit, "continuous state", Kind::state, vr++, i};
    v.nominal = p.nominal;
    variables_.push_back(v);
  }
  for (std::size_t i = 0; i < s.num_states(); ++i) {
    const models::Port& p = s.states()[i];
    variables_.push_back({std::string("der(") + state_prefix + variable_name(p.name) + ")", per_second(p.unit), "", Kind::derivative,
                          vr++, i});
  }
  for (std::size_t i = 0; i < s.num_inputs(); ++i) {
    const models::Port& p = s.inputs()[i];
    double start = 0.0;
    if (auto v = given(p)) start = *v;
    else if (auto v = fed(p.name)) start = *v;
    variables_.push_back({variable_name(p.name), p.unit, "", Kind::input, vr++, i, start});
  }
  for (std::size_t i = 0; i < s.num_outputs(); ++i) {
    const models::Port& p = s.outputs()[i];
    Variable v{variable_name(p.name), p.unit, "", Kind::output, vr++, i};
    if (!p.integral.empty()) v.integral = variable_name(p.integral);
    variables_.push_back(v);
  }
  for (std::size_t i = 0; i < s.num_event_indicators(); ++i)
    variables_.push_back({"event_indicator_" + std::to_string(i), "1", "zero crossing of the part's event indicator " +
                          std::to_string(i), Kind::indicator, vr++, i});
  std::set<std::string> seen;
  for (const Variable& v : variables_)
    if (!seen.insert(v.name).second)
      throw models::AssemblyError("two FMU variables would be called '" + v.name + "'");
}

std::string ExportedPart::variable_name(const std::string& port) const {
  return !prefix_.empty() && port.rfind(prefix_, 0) == 0 ? port.substr(prefix_.size()) : port;
}

}  // namespace hilsim::fmu_export

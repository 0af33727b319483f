#include "hilsim/fmu/model_description.hpp"

#include <pugixml.hpp>

#include <algorithm>
#include <cstring>
#include <map>
#include <sstream>

#include "hilsim/models/number_text.hpp"
#include "hilsim/models/fmi_dialect.hpp"

namespace hilsim::fmu {

const char* to_string(Causality c) {
  switch (c) {
    case Causality::parameter: return "parameter";
    case Causality::calculated_parameter: return "calculatedParameter";
    case Causality::input: return "input";
    case Causality::output: return "output";
    case Causality::local: return "local";
    case Causality::independent: return "independent";
    case Causality::structural_parameter: return "structuralParameter";
  }
  return "?";
}

const char* to_string(Variability v) {
  switch (v) {
    case Variability::constant: return "constant";
    case Variability::fixed: return "fixed";
    case Variability::tunable: return "tunable";
    case Variability::discrete: return "discrete";
    case Variability::continuous: return "continuous";
  }
  return "?";
}

std::string unusable_reason(const Variable& v) {
  if (!v.dimensions.empty()) return "an array [" + v.dimensions + "]: arrays are not supported yet";
  if (v.type == Type::other) return "of type " + v.type_name + ": hilsim passes numbers, Booleans, String and Binary";
  return "";
}

std::string why_no_port(const Variable& v) {
  if (std::string why = unusable_reason(v); !why.empty()) return why;
  if (!is_number(v.type))
    return "of type " + v.type_name + ": hilsim's ports carry numbers and Booleans, so it takes a start value, "
           "no connection";
  return "";
}

bool takes_start_value(const Variable& v) {
  if (v.variability == Variability::constant || !unusable_reason(v).empty()) return false;
  return v.causality == Causality::parameter || v.causality == Causality::input || v.initial != Initial::calculated;
}

std::string read_start_value(const ModelDescription& md, const std::string& variable, std::string_view text,
                             Value& out) {
  const std::size_t i = md.find(variable);
  if (i == npos) {
    std::vector<std::string> names;
    for (const Variable& v : md.variables) names.push_back(v.name);
    return "'" + md.model_name + "' has no variable '" + variable + "'" + did_you_mean(variable, names);
  }
  const Variable& v = md.variables[i];
  if (const std::string why = unusable_reason(v); !why.empty())
    return "'" + variable + "' is " + why + ", so it takes no start value from hilsim";
  if (!takes_start_value(v))
    return "'" + variable + "' is a " + to_string(v.variability) + " " + to_string(v.causality) + " that the FMU " +
           (v.variability == Variability::constant ? "declares constant" : "calculates (initial=\"calculated\")") +
           "; a start value can be given to a parameter, an input or a variable whose start is initial=\"exact\" or "
           "\"approx\" (such as a state's)";
  if (const std::string expected = read_value(v.type, text, out); !expected.empty())
    return "'" + variable + "' (" + v.type_name + ") cannot be '" + std::string(text) + "': " + expected;
  // Limits are doubles, as numbers: a 64-bit integer no double holds is not compared.
  const std::optional<double> value = port_value(out);
  if (value && ((v.min && *value < *v.min) || (v.max && *value > *v.max))) {
    std::string limits;
    if (v.min) limits += "min=\"" + exact(*v.min) + "\"";
    if (v.max) limits += (limits.empty() ? "" : ", ") + std::string("max=\"") + exact(*v.max) + "\"";
    return "'" + variable + "' = " + to_text(v.type, out) + " is outside the FMU's limits: " + limits +
           " in modelDescription.xml";
  }
  return "";
}

std::size_t ModelDescription::find(const std::string& name) const {
  for (std::size_t i = 0; i < variables.size(); ++i)
    if (variables[i].name == name) return i;
  return npos;
}

std::vector<std::size_t> ModelDescription::with_causality(Causality c) const {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < variables.size(); ++i)
    if (variables[i].causality == c) out.push_back(i);
  return out;
}

namespace {

class Reader {
 public:
  Reader(std::string fmu) : fmu_(std::move(fmu)) {}

  [[noreturn]] void fail(const pugi::xml_node& at, const std::string& what) const {
    std::ostringstream s;
    s << fmu_ << ": modelDescription.xml";
    if (at) s << ", <" << at.name() << (at.attribute("name") ? std::string(" name=\"") + at.attribute("name").value() + "\"" : "") << ">";
    s << ": " << what;
    throw FmuError(s.str());
  }

  double number(const pugi::xml_node& n, const char* attr) const {
    const char* text = n.attribute(attr).value();
    char* end = nullptr;
    const double v = std::strtod(text, &end);
    if (end == text || *end) fail(n, std::string("attribute ") + attr + "=\"" + text + "\" is not a number");
    return v;
  }
  std::optional<double> optional_number(const pugi::xml_node& n, const char* attr) const {
    if (!n.attribute(attr)) return std::nullopt;
    return number(n, attr);
  }
  std::uint32_t unsigned_int(const pugi::xml_node& n, const char* attr) const {
    if (!n.attribute(attr)) fail(n, std::string("attribute ") + attr + " is missing");
    const double v = number(n, attr);
    if (v < 0 || v != static_cast<double>(static_cast<std::uint32_t>(v))) fail(n, std::string(attr) + " is not an unsigned integer");
    return static_cast<std::uint32_t>(v);
  }
  bool flag(const pugi::xml_node& n, const char* attr, bool fallback) const {
    if (!n.attribute(attr)) return fallback;
    const std::string v = n.attribute(attr).value();
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    fail(n, std::string(attr) + "=\"" + v + "\" is not a boolean");
  }

  Causality causality(const pugi::xml_node& n) const {
    static const std::map<std::string, Causality> names{
        {"parameter", Causality::parameter}, {"calculatedParameter", Causality::calculated_parameter},
        {"input", Causality::input},         {"output", Causality::output},
        {"local", Causality::local},         {"independent", Causality::independent},
        {"structuralParameter", Causality::structural_parameter}};
    const std::string c = n.attribute("causality") ? n.attribute("causality").value() : "local";
    auto it = names.find(c);
    if (it == names.end()) fail(n, "causality \"" + c + "\" is not one of FMI's");
    return it->second;
  }
  Variability variability(const pugi::xml_node& n, bool real) const {
    static const std::map<std::string, Variability> names{{"constant", Variability::constant},
                                                          {"fixed", Variability::fixed},
                                                          {"tunable", Variability::tunable},
                                                          {"discrete", Variability::discrete},
                                                          {"continuous", Variability::continuous}};
    // FMI's default: continuous for real numbers (FMI 3 Float32 too), discrete for the rest.
    if (!n.attribute("variability")) return real ? Variability::continuous : Variability::discrete;
    auto it = names.find(n.attribute("variability").value());
    if (it == names.end()) fail(n, std::string("variability \"") + n.attribute("variability").value() + "\" is not one of FMI's");
    return it->second;
  }

  // Declared, else FMI's default: exact for parameters and constants (and,
  // as start values go, inputs), calculated for the rest.
  Initial initial(const pugi::xml_node& n, Causality c, Variability v) const {
    static const std::map<std::string, Initial> names{
        {"exact", Initial::exact}, {"approx", Initial::approx}, {"calculated", Initial::calculated}};
    if (!n.attribute("initial"))
      return c == Causality::parameter || c == Causality::input || v == Variability::constant ? Initial::exact
                                                                                               : Initial::calculated;
    auto it = names.find(n.attribute("initial").value());
    if (it == names.end()) fail(n, std::string("initial \"") + n.attribute("initial").value() + "\" is not one of FMI's");
    return it->second;
  }

  // A scalar's start value: the start attribute, or FMI 3's <Start value=""/>
  // of a String or Binary; arrays (whose start lists several values) and
  // types hilsim does not know have none.
  std::optional<Value> start(const pugi::xml_node& n, const Variable& v) const {
    const pugi::xml_attribute text = n.attribute("start") ? n.attribute("start") : n.child("Start").attribute("value");
    if (!text || !unusable_reason(v).empty()) return std::nullopt;
    Value out;
    if (const std::string expected = read_value(v.type, text.value(), out); !expected.empty())
      fail(n, std::string("start=\"") + text.value() + "\": " + expected);
    return out;
  }

  // FMI 3 <Dimension start="3"/> or <Dimension valueReference="7"/> (a
  // structural parameter's), "x" between them; "" for a scalar.
  std::string dimensions(const pugi::xml_node& n, const pugi::xml_node& variables) const {
    std::string out;
    for (const pugi::xml_node d : n.children("Dimension")) {
      if (!out.empty()) out += "x";
      if (d.attribute("start")) {
        out += d.attribute("start").value();
      } else {
        const pugi::xml_node p = variables.find_child_by_attribute("valueReference", d.attribute("valueReference").value());
        out += p ? p.attribute("name").value() : std::string("?");
      }
    }
    return out;
  }

 private:
  std::string fmu_;
};

// The type of a variable's element: FMI 2 Real, Integer, Enumeration (through
// the Integer calls), Boolean and String; FMI 3 its types by their names, an
// Enumeration through the Int64 calls.
Type type_of(int fmi_version, const std::string& element) {
  static const std::map<std::string, Type> fmi2{{"Real", Type::float64}, {"Integer", Type::int32},
                                                 {"Enumeration", Type::int32}, {"Boolean", Type::boolean},
                                                 {"String", Type::string}};
  static const std::map<std::string, Type> fmi3{
      {"Float64", Type::float64}, {"Float32", Type::float32}, {"Int8", Type::int8},     {"UInt8", Type::uint8},
      {"Int16", Type::int16},     {"UInt16", Type::uint16},   {"Int32", Type::int32},   {"UInt32", Type::uint32},
      {"Int64", Type::int64},     {"UInt64", Type::uint64},   {"Enumeration", Type::int64},
      {"Boolean", Type::boolean}, {"String", Type::string},   {"Binary", Type::binary}};
  const auto& types = fmi_version == 2 ? fmi2 : fmi3;
  const auto it = types.find(element);
  return it == types.end() ? Type::other : it->second;
}

// 1-based indices (FMI 2) or value references (FMI 3) as written in a
// dependencies attribute.
std::vector<std::uint32_t> numbers_in(const char* text) {
  std::vector<std::uint32_t> out;
  std::istringstream s(text);
  for (std::uint32_t n; s >> n;) out.push_back(n);
  return out;
}

}  // namespace

ModelDescription read_model_description(const std::string& xml_path, const std::string& fmu) {
  Reader r(fmu);
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(xml_path.c_str());
  if (!parsed) {
    throw FmuError(fmu + ": modelDescription.xml is not well-formed XML: " + parsed.description() + " at byte " +
                   std::to_string(parsed.offset));
  }
  const pugi::xml_node root = doc.child("fmiModelDescription");
  if (!root) throw FmuError(fmu + ": modelDescription.xml has no <fmiModelDescription> element");

  ModelDescription md;
  const std::string version = root.attribute("fmiVersion").value();
  if (version.rfind("2.", 0) == 0) md.fmi_version = 2;
  else if (version.rfind("3.", 0) == 0) md.fmi_version = 3;
  else r.fail(root, "fmiVersion \"" + version + "\": hilsim runs FMI 2.0 and 3.0 FMUs");
  md.model_name = root.attribute("modelName").value();
  md.description = root.attribute("description").value();
  md.generation_tool = root.attribute("generationTool").value();
  md.token = root.attribute(fmi::token_attribute(md.fmi_version)).value();

  md.co_simulation = static_cast<bool>(root.child("CoSimulation"));
  if (const pugi::xml_node me = root.child("ModelExchange")) {
    md.model_exchange = true;
    md.model_identifier = me.attribute("modelIdentifier").value();
    if (md.model_identifier.empty()) r.fail(me, "modelIdentifier is missing");
    md.instantiate_once_per_process = r.flag(me, "canBeInstantiatedOnlyOncePerProcess", false);
    md.needs_completed_integrator_step = md.fmi_version == 2 ? !r.flag(me, "completedIntegratorStepNotNeeded", false)
                                                             : r.flag(me, "needsCompletedIntegratorStep", false);
  }
  if (const pugi::xml_node de = root.child("DefaultExperiment")) {
    md.default_start_s = r.optional_number(de, "startTime");
    md.default_stop_s = r.optional_number(de, "stopTime");
    md.default_tolerance = r.optional_number(de, "tolerance");
    md.default_step_s = r.optional_number(de, "stepSize");
  }

  // Declared types carry units and nominals that a variable may not repeat.
  std::map<std::string, pugi::xml_node> declared;
  for (const pugi::xml_node t : root.child("TypeDefinitions").children()) {
    const pugi::xml_node typed = md.fmi_version == 2 ? t.first_child() : t;  // FMI 2: <SimpleType><Real .../>
    declared[t.attribute("name").value()] = typed;
  }
  // The node that gives a variable's attribute: its own, else its declared type's.
  auto holder = [&](const pugi::xml_node& typed, const char* declared_type, const char* name) {
    if (typed.attribute(name)) return typed;
    auto it = declared.find(declared_type);
    return it == declared.end() ? typed : it->second;
  };
  auto attribute = [&](const pugi::xml_node& typed, const char* declared_type, const char* name) {
    return holder(typed, declared_type, name).attribute(name);
  };

  const pugi::xml_node vars = root.child("ModelVariables");
  std::map<std::uint32_t, std::size_t> by_vr;  // FMI 3 refers to variables by value reference
  std::vector<std::uint32_t> derivative_ref;  // as written, resolved below
  for (const pugi::xml_node v : vars.children()) {
    Variable var;
    pugi::xml_node typed = v;  // the node with start, unit, nominal
    if (md.fmi_version == 2) {
      if (std::strcmp(v.name(), "ScalarVariable") != 0) continue;
      typed = v.first_child();
      if (!typed) r.fail(v, "has no type element (Real, Integer, Boolean, String, Enumeration)");
    }
    var.name = v.attribute("name").value();
    if (var.name.empty()) r.fail(v, "a variable without a name");
    var.type_name = typed.name();
    var.dimensions = md.fmi_version == 3 ? r.dimensions(typed, vars) : "";
    var.type = type_of(md.fmi_version, var.type_name);
    var.value_reference = r.unsigned_int(v, "valueReference");
    var.causality = r.causality(v);
    var.variability = r.variability(v, var.type_name == "Real" || var.type_name.rfind("Float", 0) == 0);
    var.initial = r.initial(v, var.causality, var.variability);
    var.start = r.start(typed, var);
    const char* declared_type = typed.attribute("declaredType").value();
    var.unit = attribute(typed, declared_type, "unit").value();
    if (is_number(var.type)) {
      var.min = r.optional_number(holder(typed, declared_type, "min"), "min");
      var.max = r.optional_number(holder(typed, declared_type, "max"), "max");
    }
    if (const pugi::xml_attribute nominal = attribute(typed, declared_type, "nominal")) {
      var.nominal = nominal.as_double(1.0);
      if (!(var.nominal > 0)) r.fail(v, "nominal must be above 0");
    }
    derivative_ref.push_back(typed.attribute("derivative") ? r.unsigned_int(typed, "derivative") : 0);
    by_vr[var.value_reference] = md.variables.size();
    md.variables.push_back(std::move(var));
  }
  auto fmi2_index = [&](const pugi::xml_node& n, std::uint32_t one_based) {
    if (one_based < 1 || one_based > md.variables.size())
      r.fail(n, "index " + std::to_string(one_based) + " names no variable (there are " +
                    std::to_string(md.variables.size()) + ")");
    return static_cast<std::size_t>(one_based - 1);
  };
  auto fmi3_index = [&](const pugi::xml_node& n, std::uint32_t vr) {
    auto it = by_vr.find(vr);
    if (it == by_vr.end()) r.fail(n, "value reference " + std::to_string(vr) + " names no variable");
    return it->second;
  };
  for (std::size_t i = 0; i < md.variables.size(); ++i) {
    if (!derivative_ref[i]) continue;
    const pugi::xml_node at = vars;  // the variable's own node is gone; its name is in the message
    md.variables[i].derivative_of =
        md.fmi_version == 2 ? fmi2_index(at, derivative_ref[i]) : fmi3_index(at, derivative_ref[i]);
  }

  const pugi::xml_node structure = root.child("ModelStructure");
  auto unknowns = [&](const char* fmi2_group, const char* fmi3_element) {
    std::vector<pugi::xml_node> out;
    if (md.fmi_version == 2) {
      for (const pugi::xml_node u : structure.child(fmi2_group).children("Unknown")) out.push_back(u);
    } else {
      for (const pugi::xml_node u : structure.children(fmi3_element)) out.push_back(u);
    }
    return out;
  };
  auto index_of = [&](const pugi::xml_node& u) {
    return md.fmi_version == 2 ? fmi2_index(u, r.unsigned_int(u, "index")) : fmi3_index(u, r.unsigned_int(u, "valueReference"));
  };
  for (const pugi::xml_node u : unknowns("Derivatives", "ContinuousStateDerivative")) {
    const std::size_t d = index_of(u);
    if (!md.variables[d].derivative_of) r.fail(u, "variable '" + md.variables[d].name + "' is listed as a state derivative but has no derivative attribute");
    md.derivatives.push_back(d);
    md.states.push_back(*md.variables[d].derivative_of);
  }
  const std::vector<std::size_t> inputs = md.with_causality(Causality::input);
  for (const pugi::xml_node u : unknowns("Outputs", "Output")) {
    std::size_t o = 0;
    if (md.fmi_version == 2) {
      o = index_of(u);
    } else {
      const std::uint32_t vr = r.unsigned_int(u, "valueReference");
      auto it = std::find_if(md.variables.begin(), md.variables.end(), [&](const Variable& v) { return v.value_reference == vr && v.causality == Causality::output; });
      if (it == md.variables.end()) r.fail(u, "value reference " + std::to_string(vr) + " names no output");
      o = static_cast<std::size_t>(it - md.variables.begin());
    }
    md.outputs.push_back(o);
    bool feedthrough = !inputs.empty();  // no dependencies attribute: on everything
    if (u.attribute("dependencies")) {
      feedthrough = false;
      for (std::uint32_t dep : numbers_in(u.attribute("dependencies").value())) {
        const std::size_t j = md.fmi_version == 2 ? fmi2_index(u, dep) : md.variables.size();
        for (std::size_t in : inputs)
          if (j == in || (md.fmi_version == 3 && md.variables[in].value_reference == dep)) feedthrough = true;
      }
    }
    md.output_feedthrough.push_back(feedthrough);
  }
  // Outputs that ModelStructure does not list (lenient: some exporters omit it).
  for (std::size_t o : md.with_causality(Causality::output))
    if (std::find(md.outputs.begin(), md.outputs.end(), o) == md.outputs.end()) {
      md.outputs.push_back(o);
      md.output_feedthrough.push_back(!inputs.empty());
    }
  md.event_indicators = md.fmi_version == 2
                            ? static_cast<std::size_t>(root.attribute("numberOfEventIndicators").as_uint(0))
                            : static_cast<std::size_t>(std::distance(structure.children("EventIndicator").begin(),
                                                                     structure.children("EventIndicator").end()));
  // FMI 2: <VendorAnnotations><Tool name="hilsim"><hilsim><Rate/>...; FMI 3: <Annotations><Annotation type="hilsim"><Rate/>...
  const pugi::xml_node hilsim = md.fmi_version == 2
                                    ? root.child("VendorAnnotations")
                                          .find_child_by_attribute("Tool", "name", fmi::kAnnotationTool)
                                          .child(fmi::kAnnotationTool)
                                    : root.child("Annotations").find_child_by_attribute("Annotation", "type", fmi::kAnnotationTool);
  for (const pugi::xml_node rate : hilsim.children(fmi::kRateElement)) {
    const std::string output = rate.attribute("output").value(), integral = rate.attribute("integral").value();
    const std::size_t o = md.find(output), i = md.find(integral);
    if (o == npos || i == npos || md.variables[o].causality != Causality::output ||
        md.variables[i].causality != Causality::output)
      throw FmuError(fmu + ": hilsim's annotation <Rate output=\"" + output + "\" integral=\"" + integral +
                     "\"/> does not name two outputs");
    md.rate_integrals[output] = integral;
  }
  return md;
}

}  // namespace hilsim::fmu

// An FMU's modelDescription.xml as hilsim uses it, for FMI 2.0 and 3.0:
// what the unit is (version, identifier, token, capabilities), its
// variables (name, value reference, causality, variability, type, start,
// unit, nominal) and its structure (continuous states and their
// derivatives, outputs and their dependencies, event indicators).
#pragma once

#include "hilsim/fmu/value.hpp"
#include "hilsim/models/error.hpp"
#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace hilsim::fmu {

// Anything wrong with an FMU before the run: the message names the FMU and
// what (the file, the XML element, the function and its status).
class FmuError : public ErrorOf<ErrorKind::input> {
 public:
  using ErrorOf::ErrorOf;
};

enum class Causality { parameter, calculated_parameter, input, output, local, independent, structural_parameter };
enum class Variability { constant, fixed, tunable, discrete, continuous };

const char* to_string(Causality c);
const char* to_string(Variability v);

enum class Initial { exact, approx, calculated };

struct Variable {
  std::string name;
  std::uint32_t value_reference = 0;
  Causality causality = Causality::local;
  Variability variability = Variability::continuous;
  Initial initial = Initial::calculated;  // as declared, else FMI's default for its causality and variability
  Type type = Type::float64;
  std::string type_name;        // as written: "Real", "Float64", "Int32", "Enumeration", ...
  // An FMI 3 array: its dimensions ("3", "2x3", a structural parameter's
  // name); "" for a scalar. hilsim cannot use arrays yet.
  std::string dimensions;
  std::optional<Value> start;   // a scalar's
  std::optional<double> min, max;  // a number's declared limits, the variable's or its declared type's
  std::string unit;             // "" when none is declared
  double nominal = 1.0;
  // For a state derivative: the index (into variables) of its state.
  std::optional<std::size_t> derivative_of;
};

// Why hilsim can pass no value of a variable ("" when it can): an array,
// or a type it does not know (Clock). A run leaves such an input alone.
std::string unusable_reason(const Variable& v);
// Why a variable cannot be a port ("" when it can): unusable_reason, or
// that it is a String or Binary, which takes a start value only.
std::string why_no_port(const Variable& v);
// Whether the importer may give it a start value before initialization:
// a parameter, an input, or a variable whose start is initial="exact" or
// "approx" (a state's initial value), never a constant.
bool takes_start_value(const Variable& v);

struct ModelDescription {
  int fmi_version = 2;  // 2 or 3
  std::string model_name, description, generation_tool;
  std::string token;  // FMI 2 guid, FMI 3 instantiationToken
  bool model_exchange = false, co_simulation = false;
  std::string model_identifier;  // of the model-exchange interface
  bool instantiate_once_per_process = false;
  bool needs_completed_integrator_step = true;
  std::size_t event_indicators = 0;
  std::vector<Variable> variables;
  std::vector<std::size_t> states, derivatives;  // indices into variables, in state order
  std::vector<std::size_t> outputs;              // causality output, in ModelStructure order
  // Per output: whether it depends directly on an input (dependencies
  // absent means on everything).
  std::vector<bool> output_feedthrough;
  std::optional<double> default_start_s, default_stop_s, default_tolerance, default_step_s;
  // hilsim's own annotation (an FMU hilsim exported): outputs that are
  // rates, each with the output that is its integral (models::Port::integral),
  // so that the coupling passes their step mean across partitions.
  std::map<std::string, std::string> rate_integrals;

  // Index of the variable called `name`, or npos.
  std::size_t find(const std::string& name) const;
  std::vector<std::size_t> with_causality(Causality c) const;
};

// Reads `text` (as a config or --set writes it: read_value) as a start
// value of `variable` into `out`. Returns what is wrong ("" when nothing):
// no such variable (with the closest name), one that takes no start value
// (and why), a text that is no value of its type (and what was expected),
// or a value outside its declared min/max.
std::string read_start_value(const ModelDescription& md, const std::string& variable, std::string_view text,
                             Value& out);

inline constexpr std::size_t npos = static_cast<std::size_t>(-1);

// Parses modelDescription.xml; `fmu` (the .fmu's path) prefixes every
// error. Throws FmuError for malformed XML, an unknown fmiVersion and
// structure that contradicts itself.
ModelDescription read_model_description(const std::string& xml_path, const std::string& fmu);

}  // namespace hilsim::fmu

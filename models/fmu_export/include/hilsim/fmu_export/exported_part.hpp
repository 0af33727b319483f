// A built-in model, or one partition of it, as an FMU sees it: the part
// built from its model's parameters, and its FMU variables with their value
// references. The exporter (hilsim export-fmu) writes modelDescription.xml
// from it; the FMU's own binary (runtime/) builds the same part from the
// same spec at instantiation, so both sides number the variables with one
// piece of code.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hilsim/models/assembly.hpp"

namespace hilsim::fmu_export {

// What to export: which model, which part of it, with what.
struct PartSpec {
  std::string model;      // a built-in model ("engine", "two_lags")
  std::string partition;  // one partition of its partitioned layout; "" the whole model
  models::ParameterSet parameters;
  // Start values of the part's inputs by port name ("cyl1.p_im"). An input
  // not named here starts at what feeds it in the whole model at t = 0
  // (another partition's output at its initial state), else at 0.
  std::map<std::string, double> input_starts;
};

// The parameter file's keys and the part's states as FMU variables:
// "parameters.geometry.bore_m", "states.airpath.T_c" (a key or a state may
// be named like a port: the airpath's output T_c).
inline constexpr const char* parameter_prefix = "parameters.";
inline constexpr const char* state_prefix = "states.";

enum class Kind { time, parameter, state, derivative, input, output, indicator };

struct Variable {
  std::string name, unit, description;
  Kind kind;
  std::uint32_t vr;   // value reference: 0 time, then in the order of Kind
  std::size_t index;  // into the parameters (entries order), x, dx, u, y or the indicators
  double start = 0.0;    // parameters and inputs
  double nominal = 1.0;  // states
  std::optional<double> min = {}, max = {};  // parameters: the range their declaration gives
  std::string integral = {};  // outputs that are rates: the output that is their integral (Port::integral)
};

class ExportedPart {
 public:
  // Throws models::AssemblyError for an unknown model or partition,
  // models::ParameterError for a bad parameter, std::invalid_argument for
  // an input start naming no input.
  explicit ExportedPart(const PartSpec& spec);

  const models::Subsystem& system() const { return *system_; }
  const std::vector<Variable>& variables() const { return variables_; }
  // The FMU's name for a port of the part: its component's name is left out
  // where the part is one component ("p_im", not "cyl1.p_im").
  std::string variable_name(const std::string& port) const;
  // The part's partitions in the model's layout, for messages.
  static std::vector<std::string> partitions_of(const std::string& model, const models::ParameterSet& parameters);

  std::size_t num_parameters() const { return num_parameters_; }

 private:
  models::Model model_;  // owns the components the part is made of
  std::shared_ptr<const models::Subsystem> system_;
  std::string prefix_;   // "cyl1." for a one-component part, else ""
  std::vector<Variable> variables_;
  std::size_t num_parameters_ = 0;
};

}  // namespace hilsim::fmu_export

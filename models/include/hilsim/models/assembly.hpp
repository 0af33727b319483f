// From components to what the executive runs. A Model is a set of named
// components and the connections between their ports; an Assembly groups
// the components into partitions. Connections inside a partition become
// direct wires of a Diagram; connections across partitions become links the
// executive exchanges once per communication step. The monolithic reference
// and the partitioned model are two groupings of the same components.
#pragma once

#include "hilsim/models/error.hpp"
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "hilsim/models/parameters.hpp"
#include "hilsim/models/subsystem.hpp"

namespace hilsim::models {

// A wiring or grouping mistake; the message names the port or component.
class AssemblyError : public ErrorOf<ErrorKind::input> {
 public:
  using ErrorOf::ErrorOf;
};

struct Connection {
  std::string from;  // "component.output"
  std::string to;    // "component.input"
  // Across partitions, pass a sample of a rate output (one with an
  // integral) instead of its mean over the step: for a sensor's reading,
  // where what matters is the value now, not what was conserved.
  bool sample = false;
};

// Partition name -> the components it holds, in order.
using Grouping = std::map<std::string, std::vector<std::string>>;

struct Model {
  std::vector<std::shared_ptr<const Subsystem>> components;
  std::vector<Connection> connections;
  // The model's own partitioned layout; empty means one partition per
  // component.
  Grouping partitions;
};

// Output `from_output` of partition `from` feeds input `to_input` of
// partition `to`, through the executive's exchange buffers. With `average`,
// `from_output` is the integral of the connected rate output and the
// consumer receives its mean rate over the last communication step.
struct Link {
  std::size_t from = 0, from_output = 0, to = 0, to_input = 0;
  bool average = false;
};

// A partition input fed by nothing inside the model: the scenario, a CAN
// command or a constant sets it.
struct ExternalInput {
  std::string name;  // "component.input"
  std::string unit;
  std::size_t partition = 0, input = 0;
  std::optional<double> start = {};  // the port's: its value when a run gives none
};

struct Partition {
  std::string name;
  std::shared_ptr<const Subsystem> system;
};

struct Assembly {
  std::vector<Partition> partitions;
  std::vector<Link> links;
  std::vector<ExternalInput> externals;

  std::size_t partition_index(std::string_view name) const;  // npos if none
};

// One partition per component, named after it.
Grouping one_partition_per_component(const Model& model);
// All components in one partition called `name`.
Grouping single_partition(const Model& model, const std::string& name);
// model.partitions, or one partition per component when it is empty.
Grouping partitioned(const Model& model);

// Throws AssemblyError for an unknown or twice-grouped component, an
// ungrouped component, an unknown port or an input connected twice.
Assembly assemble(const Model& model, const Grouping& grouping);

// The models this build knows, by name ("two_lags", ...), built from their
// parameters. Throws AssemblyError for an unknown name and ParameterError
// for bad parameters.
Model make_model(const std::string& name, const ParameterSet& params);
std::vector<std::string> known_models();
// Every parameter the model reads, as its components declare them. Throws
// AssemblyError for an unknown name.
ParameterDeclarations model_parameters(const std::string& name);

}  // namespace hilsim::models

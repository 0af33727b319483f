// The models this build can assemble, by name. Each reads its parameters
// here, once, at construction.
#include <functional>

#include "hilsim/models/assembly.hpp"
#include "hilsim/models/engine/engine_model.hpp"
#include "hilsim/models/first_order_lag.hpp"

namespace hilsim::models {

namespace {

// The seed paper's example (section 4.2): two first-order lags in series,
// U -> lag1 -> lag2 -> Y.
constexpr const char* kLags[] = {"lag1", "lag2"};

Model two_lags(const ParameterSet& p) {
  Model m;
  for (const char* name : kLags) {
    LagParameters lag;
    lag.read_declared(p, std::string(name) + ".");
    m.components.push_back(std::make_shared<FirstOrderLag>(name, lag.tau_s, lag.y0));
  }
  m.connections.push_back({"lag1.y", "lag2.u"});
  return m;
}

ParameterDeclarations two_lags_parameters() {
  ParameterDeclarations d;
  for (const char* name : kLags) d.add(name, LagParameters::kParameters, std::string(name) + ".");
  return d;
}

struct Entry {
  std::function<Model(const ParameterSet&)> make;
  std::function<ParameterDeclarations()> parameters;
};

const std::map<std::string, Entry>& catalog() {
  static const std::map<std::string, Entry> c{
      {"engine", {engine::make_engine, engine::engine_parameters}},
      {"two_lags", {two_lags, two_lags_parameters}},
  };
  return c;
}

const Entry& entry(const std::string& name) {
  auto it = catalog().find(name);
  if (it == catalog().end()) throw AssemblyError("unknown model '" + name + "'");
  return it->second;
}

}  // namespace

Model make_model(const std::string& name, const ParameterSet& params) {
  Model m = entry(name).make(params);
  params.check_all_used();
  return m;
}

ParameterDeclarations model_parameters(const std::string& name) { return entry(name).parameters(); }

std::vector<std::string> known_models() {
  std::vector<std::string> names;
  for (const auto& [k, v] : catalog()) names.push_back(k);
  return names;
}

}  // namespace hilsim::models

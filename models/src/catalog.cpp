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
Model two_lags(const ParameterSet& p) {
  Model m;
  for (const char* name : {"lag1", "lag2"}) {
    std::string key(name);
    m.components.push_back(std::make_shared<FirstOrderLag>(
        key, p.get(key + ".tau_s", 1e-6, 1e6), p.get(key + ".y0", -1e9, 1e9)));
  }
  m.connections.push_back({"lag1.y", "lag2.u"});
  return m;
}

const std::map<std::string, std::function<Model(const ParameterSet&)>>& catalog() {
  static const std::map<std::string, std::function<Model(const ParameterSet&)>> c{
      {"engine", engine::make_engine},
      {"two_lags", two_lags},
  };
  return c;
}

}  // namespace

Model make_model(const std::string& name, const ParameterSet& params) {
  auto it = catalog().find(name);
  if (it == catalog().end()) throw AssemblyError("unknown model '" + name + "'");
  Model m = it->second(params);
  params.check_all_used();
  return m;
}

std::vector<std::string> known_models() {
  std::vector<std::string> names;
  for (const auto& [k, v] : catalog()) names.push_back(k);
  return names;
}

}  // namespace hilsim::models

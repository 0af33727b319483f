#include "hilsim/executive/state_file.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "hilsim/executive/environment_error.hpp"
#include "hilsim/executive/output_file.hpp"

namespace hilsim::executive {

using nlohmann::json;

void write_state(const std::string& path, const RunState& s) {
  json parts = json::array();
  for (const PartitionState& p : s.partitions)
    parts.push_back({{"name", p.name},
                     {"x", p.x},
                     {"last_integrals", p.last_integrals},
                     {"y_last_step", p.y_last_step},
                     {"indicator_sides", p.indicator_sides},
                     {"input_samples", p.input_samples}});
  const json doc = {{"hilsim_state", 1},
                    {"model", s.model},
                    {"layout", s.layout},
                    {"coupling", s.coupling},
                    {"communication_step_s", s.communication_step_s},
                    {"steps", s.steps},
                    {"t_s", static_cast<double>(s.steps) * s.communication_step_s},
                    {"partitions", parts}};
  // nlohmann writes doubles in their shortest exact form: they read back bit for bit.
  OutputFile out(path);
  out.stream() << doc.dump(1) << "\n";
  out.commit();
}

RunState read_state(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw StateFileError(path + ": no such state file (hilsim run --save-state FILE writes one)");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw StateFileError(path + ": not a hilsim state file (" + e.what() + ")");
  }
  try {
    if (doc.value("hilsim_state", 0) != 1) throw StateFileError(path + ": not a hilsim state file (no 'hilsim_state: 1')");
    RunState s;
    s.model = doc.at("model").get<std::string>();
    s.layout = doc.at("layout").get<std::string>();
    s.coupling = doc.at("coupling").get<std::string>();
    s.communication_step_s = doc.at("communication_step_s").get<double>();
    s.steps = doc.at("steps").get<std::int64_t>();
    for (const json& p : doc.at("partitions"))
      s.partitions.push_back({p.at("name").get<std::string>(), p.at("x").get<std::vector<double>>(),
                              p.at("last_integrals").get<std::vector<double>>(),
                              p.at("y_last_step").get<std::vector<double>>(),
                              p.at("indicator_sides").get<std::vector<int>>(),
                              // absent from files of before the first-order hold
                              p.value("input_samples", std::vector<double>{})});
    return s;
  } catch (const json::exception& e) {
    throw StateFileError(path + ": a hilsim state file with a missing or malformed entry (" + e.what() + ")");
  }
}

}  // namespace hilsim::executive

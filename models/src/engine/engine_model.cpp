#include "hilsim/models/engine/engine_model.hpp"

#include "hilsim/models/engine/airpath.hpp"
#include "hilsim/models/engine/crankshaft.hpp"
#include "hilsim/models/engine/cylinder.hpp"
#include "hilsim/models/engine/friction.hpp"
#include "hilsim/models/engine/sensors.hpp"

namespace hilsim::models::engine {

Model make_engine(const ParameterSet& params) {
  const CylinderParameters cyl = CylinderParameters::read(params);
  const CrankshaftParameters crank = CrankshaftParameters::read(params);
  Model m;
  m.components.push_back(std::make_shared<Airpath>("airpath", AirpathParameters::read(params), kCylinders));
  m.components.push_back(std::make_shared<Crankshaft>("crankshaft", crank, kCylinders));
  m.components.push_back(std::make_shared<Friction>(
      "friction", FrictionParameters::read(params, cyl.stroke_m, kCylinders * cyl.displacement_m3()), kCylinders));
  m.components.push_back(std::make_shared<Sensors>("sensors", SensorParameters::read(params), kCylinders));

  auto connect = [&](const std::string& from, const std::string& to) { m.connections.push_back({from, to}); };
  auto sample = [&](const std::string& from, const std::string& to) { m.connections.push_back({from, to, true}); };
  m.partitions["airpath"] = {"airpath", "crankshaft", "friction", "sensors"};
  for (std::size_t c = 1; c <= kCylinders; ++c) {
    const std::string n = std::to_string(c), name = "cyl" + n;
    // Where this cylinder fires on the 720-degree crank cycle (firing order 1-3-4-2).
    const double phase_deg = params.get(kFiringPhase, "firing." + name);
    m.components.push_back(std::make_shared<Cylinder>(name, cyl, phase_deg, crank.theta0_deg));
    m.partitions[name] = {name};
    for (const char* port : {"p_im", "T_im", "p_em", "T_em", "F_em", "cam_in", "cam_ex"})
      connect(std::string("airpath.") + port, name + "." + port);
    connect("crankshaft.omega", name + ".omega");
    for (const char* port : {"mdot_iv", "Hdot_iv", "mdot_ev", "Hdot_ev", "Fdot_ev"})
      connect(name + "." + port, std::string("airpath.") + port + "_" + n);
    // The crankshaft integrates the torque (its step mean conserves the
    // angular impulse); the torque sensor reads it as it is.
    connect(name + ".tau_ind", "crankshaft.tau_ind_" + n);
    sample(name + ".tau_ind", "sensors.tau_ind_" + n);
    connect(name + ".p_peak", "friction.p_peak_" + n);
  }
  connect("crankshaft.omega", "friction.omega");
  connect("friction.tau_friction", "crankshaft.tau_friction");
  connect("friction.tau_friction", "sensors.tau_friction");
  connect("crankshaft.omega", "sensors.omega");
  connect("crankshaft.theta", "sensors.theta");
  for (const char* port : {"p_im", "T_im", "p_boost", "p_em", "T_em", "lambda_em", "mdot_c", "omega_tc", "throttle",
                           "wastegate", "cam_in", "cam_ex"})
    connect(std::string("airpath.") + port, std::string("sensors.") + port);
  return m;
}

ParameterDeclarations engine_parameters() {
  ParameterDeclarations d;
  d.add("airpath", Gases::kParameters);
  d.add("airpath", AirpathParameters::kParameters);
  d.add("crankshaft", CrankshaftParameters::kParameters);
  d.add("friction", FrictionParameters::kParameters);
  d.add("sensors", SensorParameters::kParameters);
  d.add("cylinders", Gases::kParameters);
  d.add("cylinders", CylinderParameters::kParameters);
  for (const char* prefix : {"valves.intake.", "valves.exhaust."})
    d.add("cylinders", CylinderParameters::Valve::kParameters, prefix);
  for (std::size_t c = 1; c <= kCylinders; ++c) {
    const std::string name = "cyl" + std::to_string(c);
    d.add(name, {&kFiringPhase, 1}, "firing." + name);
  }
  return d;
}

}  // namespace hilsim::models::engine

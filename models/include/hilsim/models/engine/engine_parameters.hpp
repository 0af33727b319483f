// What the engine's parameter declarations share: where each one's equations
// are written (the sections of docs/engine-model.md, the "source" of a
// declaration; a value's own source is beside it in configs/params/), and the
// parameters that more than one component reads, declared here once.
#pragma once

#include <string_view>

#include "hilsim/models/parameters.hpp"

namespace hilsim::models::engine {

inline constexpr std::string_view kKinematicsDoc = "engine-model.md, Kinematics";
inline constexpr std::string_view kGasDoc = "engine-model.md, Gas";
inline constexpr std::string_view kCylinderDoc = "engine-model.md, Cylinder";
inline constexpr std::string_view kCombustionDoc = "engine-model.md, Combustion";
inline constexpr std::string_view kHeatTransferDoc = "engine-model.md, Wall heat transfer";
inline constexpr std::string_view kInjectionDoc = "engine-model.md, Port injection and the x-tau wall film";
inline constexpr std::string_view kAirpathDoc = "engine-model.md, Airpath";
inline constexpr std::string_view kCrankshaftDoc = "engine-model.md, Crankshaft, friction and load";
inline constexpr std::string_view kSensorsDoc = "engine-model.md, Sensors";
inline constexpr std::string_view kPartitioningDoc = "engine-model.md, Partitioning";

// Read by the airpath, the cylinders and the sensors (AFR and lambda).
inline constexpr ParameterSpec kAfrStoich{"fuel.afr_stoich", "1", 1, 30, kGasDoc};
// The orifice's linear segment (gas_dynamics.hpp): the valves, the throttle and the wastegate.
inline constexpr ParameterSpec kPsiLinearAbove{"valves.psi_linear_above", "1", 0.9, 0.9999, kGasDoc};
// The exhaust temperature at t = 0: the airpath's manifold and the sensor's thermocouple.
inline constexpr ParameterSpec kInitialExhaustTemperature{"airpath_init.T_exhaust_K", "K", 250, 1500, kAirpathDoc};
// Where a cylinder fires on the 720-degree crank cycle: "firing.cyl<N>" + this key.
inline constexpr ParameterSpec kFiringPhase{"_deg", "deg", 0, 720, kPartitioningDoc};

}  // namespace hilsim::models::engine

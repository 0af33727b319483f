// The FMU's binary, loaded: the handle and the model-exchange functions of
// its FMI version, resolved once (an FMU missing one is refused).
#pragma once

#include <string>

extern "C" {
#include "fmi2FunctionTypes.h"
#include "fmi3FunctionTypes.h"
}

namespace hilsim::fmu {

struct Fmi2Functions {
  fmi2InstantiateTYPE* instantiate;
  fmi2FreeInstanceTYPE* free_instance;
  fmi2SetDebugLoggingTYPE* set_debug_logging;
  fmi2SetupExperimentTYPE* setup_experiment;
  fmi2EnterInitializationModeTYPE* enter_initialization_mode;
  fmi2ExitInitializationModeTYPE* exit_initialization_mode;
  fmi2TerminateTYPE* terminate;
  fmi2GetRealTYPE* get_real;
  fmi2GetIntegerTYPE* get_integer;
  fmi2GetBooleanTYPE* get_boolean;
  fmi2SetRealTYPE* set_real;
  fmi2SetIntegerTYPE* set_integer;
  fmi2SetBooleanTYPE* set_boolean;
  fmi2SetStringTYPE* set_string;
  fmi2EnterEventModeTYPE* enter_event_mode;
  fmi2NewDiscreteStatesTYPE* new_discrete_states;
  fmi2EnterContinuousTimeModeTYPE* enter_continuous_time_mode;
  fmi2CompletedIntegratorStepTYPE* completed_integrator_step;
  fmi2SetTimeTYPE* set_time;
  fmi2SetContinuousStatesTYPE* set_continuous_states;
  fmi2GetDerivativesTYPE* get_derivatives;
  fmi2GetEventIndicatorsTYPE* get_event_indicators;
  fmi2GetContinuousStatesTYPE* get_continuous_states;
  fmi2GetNominalsOfContinuousStatesTYPE* get_nominals;
};

struct Fmi3Functions {
  fmi3InstantiateModelExchangeTYPE* instantiate;
  fmi3FreeInstanceTYPE* free_instance;
  fmi3EnterInitializationModeTYPE* enter_initialization_mode;
  fmi3ExitInitializationModeTYPE* exit_initialization_mode;
  fmi3TerminateTYPE* terminate;
  fmi3GetFloat64TYPE* get_float64;
  fmi3GetFloat32TYPE* get_float32;
  fmi3GetInt8TYPE* get_int8;
  fmi3GetUInt8TYPE* get_uint8;
  fmi3GetInt16TYPE* get_int16;
  fmi3GetUInt16TYPE* get_uint16;
  fmi3GetInt32TYPE* get_int32;
  fmi3GetUInt32TYPE* get_uint32;
  fmi3GetInt64TYPE* get_int64;
  fmi3GetUInt64TYPE* get_uint64;
  fmi3GetBooleanTYPE* get_boolean;
  fmi3SetFloat64TYPE* set_float64;
  fmi3SetFloat32TYPE* set_float32;
  fmi3SetInt8TYPE* set_int8;
  fmi3SetUInt8TYPE* set_uint8;
  fmi3SetInt16TYPE* set_int16;
  fmi3SetUInt16TYPE* set_uint16;
  fmi3SetInt32TYPE* set_int32;
  fmi3SetUInt32TYPE* set_uint32;
  fmi3SetInt64TYPE* set_int64;
  fmi3SetUInt64TYPE* set_uint64;
  fmi3SetBooleanTYPE* set_boolean;
  fmi3SetStringTYPE* set_string;
  fmi3SetBinaryTYPE* set_binary;
  fmi3EnterEventModeTYPE* enter_event_mode;
  fmi3UpdateDiscreteStatesTYPE* update_discrete_states;
  fmi3EnterContinuousTimeModeTYPE* enter_continuous_time_mode;
  fmi3CompletedIntegratorStepTYPE* completed_integrator_step;
  fmi3SetTimeTYPE* set_time;
  fmi3SetContinuousStatesTYPE* set_continuous_states;
  fmi3GetContinuousStateDerivativesTYPE* get_derivatives;
  fmi3GetEventIndicatorsTYPE* get_event_indicators;
  fmi3GetContinuousStatesTYPE* get_continuous_states;
  fmi3GetNominalsOfContinuousStatesTYPE* get_nominals;
};

struct Library {
  void* handle = nullptr;
  std::string binary;  // the .so's path inside the unpacked folder
  Fmi2Functions fmi2{};
  Fmi3Functions fmi3{};
};

}  // namespace hilsim::fmu

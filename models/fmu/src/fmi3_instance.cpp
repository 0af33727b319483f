// FMI 3.0 model exchange: its functions as fmi_instance.hpp's Api.
#include "fmi_instance.hpp"
#include "library.hpp"

namespace hilsim::fmu {

namespace {

void log_message(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category, fmi3String message) {
  static_cast<models::MessageLog*>(env)->record(status, category, message);
}

class Fmi3 {
 public:
  using Bool = fmi3Boolean;
  static constexpr int version = 3;

  Fmi3(const Fmu& fmu, const std::string& name, models::MessageLog& log) : f_(fmu.library().fmi3) {
    // FMI 3 takes the resources folder as a path ending in a separator.
    const std::string resources = fmu.folder() + "/resources/";
    c_ = f_.instantiate(name.c_str(), fmu.description().token.c_str(), resources.c_str(), fmi3False, fmi3True, &log,
                        log_message);
    if (!c_) throw FmuError(fmu.path() + ": fmi3InstantiateModelExchange returned no instance for '" + name + "'");
  }
  ~Fmi3() { f_.free_instance(c_); }
  Fmi3(const Fmi3&) = delete;
  Fmi3& operator=(const Fmi3&) = delete;

  Call enter_initialization_mode() {
    return {"fmi3EnterInitializationMode", f_.enter_initialization_mode(c_, fmi3False, 0.0, 0.0, fmi3False, 0.0)};
  }
  Call exit_initialization_mode() { return {"fmi3ExitInitializationMode", f_.exit_initialization_mode(c_)}; }
  Call terminate() { return {"fmi3Terminate", f_.terminate(c_)}; }
  Call enter_event_mode() { return {"fmi3EnterEventMode", f_.enter_event_mode(c_)}; }
  Call enter_continuous_time_mode() { return {"fmi3EnterContinuousTimeMode", f_.enter_continuous_time_mode(c_)}; }
  Call update_discrete_states(bool& again, bool& end, bool& states_changed, bool& next_defined, double& next) {
    fmi3Boolean nominals_changed = fmi3False;
    return {"fmi3UpdateDiscreteStates",
            f_.update_discrete_states(c_, &again, &end, &nominals_changed, &states_changed, &next_defined, &next)};
  }
  Call completed_step(bool& enter_event_mode, bool& terminate) {
    return {"fmi3CompletedIntegratorStep", f_.completed_integrator_step(c_, fmi3True, &enter_event_mode, &terminate)};
  }
  Call set_time(double t) { return {"fmi3SetTime", f_.set_time(c_, t)}; }
  Call set_states(std::span<const double> x) {
    return {"fmi3SetContinuousStates", f_.set_continuous_states(c_, x.data(), x.size())};
  }
  Call get_states(std::span<double> x) {
    return {"fmi3GetContinuousStates", f_.get_continuous_states(c_, x.data(), x.size())};
  }
  Call get_nominals(std::span<double> n) {
    return {"fmi3GetNominalsOfContinuousStates", f_.get_nominals(c_, n.data(), n.size())};
  }
  Call get_derivatives(std::span<double> dx) {
    return {"fmi3GetContinuousStateDerivatives", f_.get_derivatives(c_, dx.data(), dx.size())};
  }
  Call get_indicators(std::span<double> g) {
    return {"fmi3GetEventIndicators", f_.get_event_indicators(c_, g.data(), g.size())};
  }
  // FMI 3 takes the number of values beside the number of references (arrays): one value each here.
  Call set(Type type, const fmi3ValueReference* vr, std::size_t n, const void* v) {
    switch (type) {
      case Type::float64: return {"fmi3SetFloat64", f_.set_float64(c_, vr, n, static_cast<const fmi3Float64*>(v), n)};
      case Type::float32: return {"fmi3SetFloat32", f_.set_float32(c_, vr, n, static_cast<const fmi3Float32*>(v), n)};
      case Type::int8: return {"fmi3SetInt8", f_.set_int8(c_, vr, n, static_cast<const fmi3Int8*>(v), n)};
      case Type::uint8: return {"fmi3SetUInt8", f_.set_uint8(c_, vr, n, static_cast<const fmi3UInt8*>(v), n)};
      case Type::int16: return {"fmi3SetInt16", f_.set_int16(c_, vr, n, static_cast<const fmi3Int16*>(v), n)};
      case Type::uint16: return {"fmi3SetUInt16", f_.set_uint16(c_, vr, n, static_cast<const fmi3UInt16*>(v), n)};
      case Type::int32: return {"fmi3SetInt32", f_.set_int32(c_, vr, n, static_cast<const fmi3Int32*>(v), n)};
      case Type::uint32: return {"fmi3SetUInt32", f_.set_uint32(c_, vr, n, static_cast<const fmi3UInt32*>(v), n)};
      case Type::int64: return {"fmi3SetInt64", f_.set_int64(c_, vr, n, static_cast<const fmi3Int64*>(v), n)};
      case Type::uint64: return {"fmi3SetUInt64", f_.set_uint64(c_, vr, n, static_cast<const fmi3UInt64*>(v), n)};
      case Type::boolean: return {"fmi3SetBoolean", f_.set_boolean(c_, vr, n, static_cast<const fmi3Boolean*>(v), n)};
      default: return {"fmi3Set (no number type)", fmi3Fatal};
    }
  }
  Call get(Type type, const fmi3ValueReference* vr, std::size_t n, void* v) {
    switch (type) {
      case Type::float64: return {"fmi3GetFloat64", f_.get_float64(c_, vr, n, static_cast<fmi3Float64*>(v), n)};
      case Type::float32: return {"fmi3GetFloat32", f_.get_float32(c_, vr, n, static_cast<fmi3Float32*>(v), n)};
      case Type::int8: return {"fmi3GetInt8", f_.get_int8(c_, vr, n, static_cast<fmi3Int8*>(v), n)};
      case Type::uint8: return {"fmi3GetUInt8", f_.get_uint8(c_, vr, n, static_cast<fmi3UInt8*>(v), n)};
      case Type::int16: return {"fmi3GetInt16", f_.get_int16(c_, vr, n, static_cast<fmi3Int16*>(v), n)};
      case Type::uint16: return {"fmi3GetUInt16", f_.get_uint16(c_, vr, n, static_cast<fmi3UInt16*>(v), n)};
      case Type::int32: return {"fmi3GetInt32", f_.get_int32(c_, vr, n, static_cast<fmi3Int32*>(v), n)};
      case Type::uint32: return {"fmi3GetUInt32", f_.get_uint32(c_, vr, n, static_cast<fmi3UInt32*>(v), n)};
      case Type::int64: return {"fmi3GetInt64", f_.get_int64(c_, vr, n, static_cast<fmi3Int64*>(v), n)};
      case Type::uint64: return {"fmi3GetUInt64", f_.get_uint64(c_, vr, n, static_cast<fmi3UInt64*>(v), n)};
      case Type::boolean: return {"fmi3GetBoolean", f_.get_boolean(c_, vr, n, static_cast<fmi3Boolean*>(v), n)};
      default: return {"fmi3Get (no number type)", fmi3Fatal};
    }
  }
  // A String, or a Binary's bytes.
  Call set_text(Type type, const fmi3ValueReference* vr, const std::string& text) {
    if (type == Type::binary) {
      const std::size_t size = text.size();
      const fmi3Binary bytes = reinterpret_cast<const fmi3Byte*>(text.data());
      return {"fmi3SetBinary", f_.set_binary(c_, vr, 1, &size, &bytes, 1)};
    }
    const fmi3String value = text.c_str();
    return {"fmi3SetString", f_.set_string(c_, vr, 1, &value, 1)};
  }

 private:
  const Fmi3Functions& f_;
  fmi3Instance c_ = nullptr;
};

}  // namespace

std::unique_ptr<Instance> make_fmi3_instance(const Fmu& fmu, const std::string& name, models::MessageLog& log,
                                             std::size_t scratch) {
  return std::make_unique<FmiInstance<Fmi3>>(fmu, name, log, scratch);
}

}  // namespace hilsim::fmu

// What the FMI 2 and FMI 3 entry points (fmi2_functions.cpp,
// fmi3_functions.cpp) are written with, once for both, so that an entry
// point of either version is its arguments handed to ExportedInstance and
// nothing else: the handle the importer holds, instantiation, the one
// guard every call on an instance goes through, and the one way to write a
// function this FMU does not provide. A version adds its logger (how its
// callback is called) and its status type, whose values are Status's.
#pragma once

#include <exception>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "exported_instance.hpp"
#include "resource_path.hpp"

namespace hilsim::fmu_export {

// What an fmi2Component or fmi3Instance points to.
struct Handle {
  ExportedInstance::Logger log;  // the importer's callback, what the version's call of it needs bound
  std::unique_ptr<ExportedInstance> instance;
};

// Whether a version's statuses, OK to Fatal, are Status's values, as call() takes them to be.
template <class S>
constexpr bool same_statuses(S ok_, S warning_, S discard_, S error_, S fatal_) {
  return static_cast<int>(ok_) == ok && static_cast<int>(warning_) == warning &&
         static_cast<int>(discard_) == discard && static_cast<int>(error_) == error &&
         static_cast<int>(fatal_) == fatal;
}

inline constexpr const char* kModelExchangeOnly = "this FMU is for model exchange only";

// An instantiation that makes no instance: null, with why logged naming the function.
inline void* refuse(const ExportedInstance::Logger& log, const char* fn, const std::string& why) {
  log(error, "logStatusError", std::string(fn) + ": " + why);
  return nullptr;
}

// The handle of an fmi2Instantiate or fmi3InstantiateModelExchange, or null
// with why logged (a resource it cannot use, another FMU's token).
inline void* instantiate(int version, const char* fn, const ExportedInstance::Logger& log,
                         const char* resource_location, const char* token, bool logging_on) {
  try {
    auto h = std::make_unique<Handle>(Handle{log, nullptr});
    h->instance =
        std::make_unique<ExportedInstance>(version, resources_path(resource_location), token ? token : "", log);
    h->instance->set_debug_logging(logging_on, {});
    return h.release();
  } catch (const std::exception& e) {
    return refuse(log, fn, e.what());
  }
}

inline void free_instance(void* c) { delete static_cast<Handle*>(c); }

// The guard of every entry point that takes an instance: `f` (a member of
// ExportedInstance, or a function taking one) called with the function's
// name and `args`, its Status as the version's S. A null instance is Error;
// an exception (out of memory) is Fatal, logged, never thrown into the importer.
template <class S, class F, class... Args>
S call(void* c, const char* fn, F&& f, Args&&... args) {
  if (!c) return static_cast<S>(error);
  Handle& h = *static_cast<Handle*>(c);
  try {
    return static_cast<S>(std::invoke(std::forward<F>(f), *h.instance, fn, std::forward<Args>(args)...));
  } catch (const std::exception& e) {
    h.log(fatal, "logStatusError", std::string(fn) + ": " + e.what());
    return static_cast<S>(fatal);
  }
}

// fmi2SetDebugLogging, fmi3SetDebugLogging: the categories named (none: all).
inline Status debug_logging(ExportedInstance& i, const char*, bool on, std::size_t n, const char* const categories[]) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < n; ++k)
    if (categories && categories[k]) names.emplace_back(categories[k]);
  i.set_debug_logging(on, names);
  return ok;
}

}  // namespace hilsim::fmu_export

// An entry point this FMU does not provide, with the standard's arguments
// after the instance (fmi2Component and fmi3Instance are both void*): Error,
// logged naming it ("fmi3GetClock: not provided by this FMU").
#define HILSIM_FMI_UNSUPPORTED(S, name, ...)                                                             \
  S name(void* c __VA_OPT__(, ) __VA_ARGS__) {                                                           \
    return ::hilsim::fmu_export::call<S>(c, #name, &::hilsim::fmu_export::ExportedInstance::unsupported); \
  }

#include "hilsim/fmu/fmu.hpp"

#include <dlfcn.h>
#include <zip.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <vector>

#include "library.hpp"
#include "hilsim/models/fmi_dialect.hpp"

namespace hilsim::fmu {

namespace fs = std::filesystem;

namespace {

// Extracts every entry of the zip at `path` below `folder`; entries that
// would land outside it (absolute, "..") are refused.
void unzip(const std::string& path, const fs::path& folder) {
  int error = 0;
  zip_t* zip = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (!zip) {
    zip_error_t e;
    zip_error_init_with_code(&e, error);
    const std::string why = zip_error_strerror(&e);
    zip_error_fini(&e);
    throw FmuError(path + ": not an FMU (an FMU is a zip archive): " + why);
  }
  struct Closer {
    zip_t* z;
    ~Closer() { zip_discard(z); }
  } closer{zip};
  const zip_int64_t n = zip_get_num_entries(zip, 0);
  std::vector<char> buffer(1 << 16);
  for (zip_int64_t i = 0; i < n; ++i) {
    const char* name = zip_get_name(zip, static_cast<zip_uint64_t>(i), 0);
    if (!name) continue;
    const fs::path rel = fs::path(name).lexically_normal();
    if (rel.is_absolute() || rel.string().rfind("..", 0) == 0)
      throw FmuError(path + ": the archive's entry '" + name + "' points outside the FMU");
    const fs::path out = folder / rel;
    if (std::string(name).back() == '/') {
      fs::create_directories(out);
      continue;
    }
    fs::create_directories(out.parent_path());
    zip_file_t* f = zip_fopen_index(zip, static_cast<zip_uint64_t>(i), 0);
    if (!f) throw FmuError(path + ": cannot read the archive's entry '" + name + "': " + zip_strerror(zip));
    std::ofstream file(out, std::ios::binary);
    for (zip_int64_t got; (got = zip_fread(f, buffer.data(), buffer.size())) > 0;)
      file.write(buffer.data(), got);
    zip_fclose(f);
    if (!file) throw FmuError(path + ": cannot unpack '" + name + "' into " + out.string());
  }
}

template <class F>
void resolve(const Library& lib, const std::string& fmu, const std::string& prefix, const char* name, F*& out) {
  const std::string symbol = prefix + name;
  out = reinterpret_cast<F*>(dlsym(lib.handle, symbol.c_str()));
  if (!out) throw FmuError(fmu + ": its binary " + lib.binary + " lacks the function " + symbol);
}

void resolve_fmi2(Library& l, const std::string& fmu) {
  Fmi2Functions& f = l.fmi2;
  const std::string p = "fmi2";
  resolve(l, fmu, p, "Instantiate", f.instantiate);
  resolve(l, fmu, p, "FreeInstance", f.free_instance);
  resolve(l, fmu, p, "SetDebugLogging", f.set_debug_logging);
  resolve(l, fmu, p, "SetupExperiment", f.setup_experiment);
  resolve(l, fmu, p, "EnterInitializationMode", f.enter_initialization_mode);
  resolve(l, fmu, p, "ExitInitializationMode", f.exit_initialization_mode);
  resolve(l, fmu, p, "Terminate", f.terminate);
  resolve(l, fmu, p, "GetReal", f.get_real);
  resolve(l, fmu, p, "GetInteger", f.get_integer);
  resolve(l, fmu, p, "GetBoolean", f.get_boolean);
  resolve(l, fmu, p, "SetReal", f.set_real);
  resolve(l, fmu, p, "SetInteger", f.set_integer);
  resolve(l, fmu, p, "SetBoolean", f.set_boolean);
  resolve(l, fmu, p, "SetString", f.set_string);
  resolve(l, fmu, p, "EnterEventMode", f.enter_event_mode);
  resolve(l, fmu, p, "NewDiscreteStates", f.new_discrete_states);
  resolve(l, fmu, p, "EnterContinuousTimeMode", f.enter_continuous_time_mode);
  resolve(l, fmu, p, "CompletedIntegratorStep", f.completed_integrator_step);
  resolve(l, fmu, p, "SetTime", f.set_time);
  resolve(l, fmu, p, "SetContinuousStates", f.set_continuous_states);
  resolve(l, fmu, p, "GetDerivatives", f.get_derivatives);
  resolve(l, fmu, p, "GetEventIndicators", f.get_event_indicators);
  resolve(l, fmu, p, "GetContinuousStates", f.get_continuous_states);
  resolve(l, fmu, p, "GetNominalsOfContinuousStates", f.get_nominals);
}

void resolve_fmi3(Library& l, const std::string& fmu) {
  Fmi3Functions& f = l.fmi3;
  const std::string p = "fmi3";
  resolve(l, fmu, p, "InstantiateModelExchange", f.instantiate);
  resolve(l, fmu, p, "FreeInstance", f.free_instance);
  resolve(l, fmu, p, "EnterInitializationMode", f.enter_initialization_mode);
  resolve(l, fmu, p, "ExitInitializationMode", f.exit_initialization_mode);
  resolve(l, fmu, p, "Terminate", f.terminate);
  resolve(l, fmu, p, "GetFloat64", f.get_float64);
  resolve(l, fmu, p, "GetFloat32", f.get_float32);
  resolve(l, fmu, p, "GetInt8", f.get_int8);
  resolve(l, fmu, p, "GetUInt8", f.get_uint8);
  resolve(l, fmu, p, "GetInt16", f.get_int16);
  resolve(l, fmu, p, "GetUInt16", f.get_uint16);
  resolve(l, fmu, p, "GetInt32", f.get_int32);
  resolve(l, fmu, p, "GetUInt32", f.get_uint32);
  resolve(l, fmu, p, "GetInt64", f.get_int64);
  resolve(l, fmu, p, "GetUInt64", f.get_uint64);
  resolve(l, fmu, p, "GetBoolean", f.get_boolean);
  resolve(l, fmu, p, "SetFloat64", f.set_float64);
  resolve(l, fmu, p, "SetFloat32", f.set_float32);
  resolve(l, fmu, p, "SetInt8", f.set_int8);
  resolve(l, fmu, p, "SetUInt8", f.set_uint8);
  resolve(l, fmu, p, "SetInt16", f.set_int16);
  resolve(l, fmu, p, "SetUInt16", f.set_uint16);
  resolve(l, fmu, p, "SetInt32", f.set_int32);
  resolve(l, fmu, p, "SetUInt32", f.set_uint32);
  resolve(l, fmu, p, "SetInt64", f.set_int64);
  resolve(l, fmu, p, "SetUInt64", f.set_uint64);
  resolve(l, fmu, p, "SetBoolean", f.set_boolean);
  resolve(l, fmu, p, "SetString", f.set_string);
  resolve(l, fmu, p, "SetBinary", f.set_binary);
  resolve(l, fmu, p, "EnterEventMode", f.enter_event_mode);
  resolve(l, fmu, p, "UpdateDiscreteStates", f.update_discrete_states);
  resolve(l, fmu, p, "EnterContinuousTimeMode", f.enter_continuous_time_mode);
  resolve(l, fmu, p, "CompletedIntegratorStep", f.completed_integrator_step);
  resolve(l, fmu, p, "SetTime", f.set_time);
  resolve(l, fmu, p, "SetContinuousStates", f.set_continuous_states);
  resolve(l, fmu, p, "GetContinuousStateDerivatives", f.get_derivatives);
  resolve(l, fmu, p, "GetEventIndicators", f.get_event_indicators);
  resolve(l, fmu, p, "GetContinuousStates", f.get_continuous_states);
  resolve(l, fmu, p, "GetNominalsOfContinuousStates", f.get_nominals);
}

}  // namespace

std::shared_ptr<Fmu> Fmu::open(const std::string& path) {
  if (!fs::is_regular_file(path)) throw FmuError(path + ": no such FMU file");
  // An FMU open in this process is shared, by its canonical path: one
  // unpacked folder and one loaded binary for all its instances.
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<Fmu>> open_fmus;
  std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<Fmu>& open = open_fmus[fs::canonical(path).string()];
  if (auto shared = open.lock()) return shared;
  std::shared_ptr<Fmu> fmu(new Fmu);
  fmu->path_ = path;
  // A folder of its own under $TMPDIR, removed by ~Fmu.
  std::string pattern = (fs::temp_directory_path() / "hilsim-fmu-XXXXXX").string();
  if (!mkdtemp(pattern.data())) throw FmuError(path + ": cannot make a folder to unpack it in " + fs::temp_directory_path().string());
  fmu->folder_ = pattern;
  unzip(path, fmu->folder_);
  const fs::path xml = fs::path(fmu->folder_) / "modelDescription.xml";
  if (!fs::is_regular_file(xml)) throw FmuError(path + ": the archive has no modelDescription.xml at its top");
  fmu->description_ = read_model_description(xml.string(), path);
  const ModelDescription& md = fmu->description_;
  if (!md.model_exchange)
    throw FmuError(path + ": '" + md.model_name + "' is FMI " + std::to_string(md.fmi_version) +
                   (md.co_simulation ? " co-simulation only" : " without a model-exchange interface") +
                   "; hilsim runs model-exchange FMUs (export it for model exchange)");
  fmu->library_ = std::make_unique<Library>();
  Library& lib = *fmu->library_;
  // FMI 2 names the platform linux64, FMI 3 x86_64-linux; either is taken
  // (exporters mix them up), the version's own first.
  const fs::path binaries = fs::path(fmu->folder_) / "binaries";
  for (const char* platform : {fmi::linux_platform(md.fmi_version), fmi::linux_platform(md.fmi_version == 2 ? 3 : 2)}) {
    lib.binary = (binaries / platform / (md.model_identifier + ".so")).string();
    if (fs::is_regular_file(lib.binary)) break;
  }
  if (!fs::is_regular_file(lib.binary)) {
    std::string found;
    if (fs::is_directory(binaries))
      for (const auto& e : fs::directory_iterator(binaries)) found += (found.empty() ? "" : ", ") + e.path().filename().string();
    throw FmuError(path + ": no binary for Linux x86_64 (binaries/" + fmi::linux_platform(md.fmi_version) +
                   "/" + md.model_identifier + ".so)" + (found.empty() ? "" : "; the FMU has binaries for: " + found));
  }
  // RTLD_LOCAL: two FMUs exporting the same fmi2* names do not collide.
  lib.handle = dlopen(lib.binary.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!lib.handle) throw FmuError(path + ": cannot load its binary: " + dlerror());
  if (md.fmi_version == 2) resolve_fmi2(lib, path);
  else resolve_fmi3(lib, path);
  open = fmu;
  return fmu;
}

Fmu::~Fmu() {
  if (library_ && library_->handle) dlclose(library_->handle);
  std::error_code ignored;
  if (!folder_.empty()) fs::remove_all(folder_, ignored);
}

}  // namespace hilsim::fmu

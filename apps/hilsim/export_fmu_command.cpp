// hilsim export-fmu: a built-in model, or a partition of it, as an FMI
// 2.0/3.0 model-exchange FMU for other tools (and for hilsim itself).
#include <cstdint>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "command.hpp"
#include "hilsim/config/run_config.hpp"
#include "hilsim/fmu_export/package.hpp"
#include "hilsim/report/run_folder.hpp"

#ifndef HILSIM_VERSION
#define HILSIM_VERSION "unknown"
#endif

namespace hilsim::app {

namespace {

namespace fs = std::filesystem;

struct ExportOptions {
  std::string config;                  // a run config: its model, parameters and inputs
  std::string model, parameters;       // or these two
  std::vector<std::string> partitions; // empty: the whole model; "*": each partition
  int fmi_version = 2;
  std::string out;                     // the .fmu, or the folder for several
};

// The FMU binary is built beside the hilsim executable.
std::string runtime_path() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return (ec ? fs::path(".") : self.parent_path()) / "hilsim_fmu_runtime.so";
}

std::uint64_t fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) h = (h ^ c) * 1099511628211ull;
  return h;
}

// Writes the FMU(s) and prints what each is. Throws hilsim::Error.
void export_fmus(const ExportOptions& o) {
  fmu_export::PartSpec spec;
  if (!o.config.empty()) {
    const config::RunConfig cfg = config::load_core_config(o.config);
    if (cfg.model_name == "system")
      throw config::ConfigError(o.config + ": model 'system' is made of FMUs already; export-fmu exports built-in models");
    spec.model = cfg.model_name;
    spec.parameters = config::load_parameters(cfg.parameters_file);
    for (const auto& in : cfg.inputs) spec.input_starts[in.name] = in.value;
  } else {
    if (o.model.empty() || o.parameters.empty())
      throw config::ConfigError("export-fmu: give --config RUN.yaml, or --model NAME with --parameters FILE");
    spec.model = o.model;
    spec.parameters = config::load_parameters(o.parameters);
  }
  std::vector<std::string> parts = o.partitions;
  if (parts.size() == 1 && parts[0] == "*") parts = fmu_export::ExportedPart::partitions_of(spec.model, spec.parameters);
  if (parts.empty()) parts.push_back("");
  // Several FMUs go into a folder, each named after its part.
  const bool several = parts.size() > 1 || (o.partitions.size() == 1 && o.partitions[0] == "*");
  // Its folder made as --out's are (a missing one is created).
  const fs::path folder = several ? fs::path(o.out) : fs::absolute(o.out).parent_path();
  report::create_output_folder(folder.string(), "choose another with -o");
  for (const std::string& partition : parts) {
    spec.partition = partition;
    const std::string part = partition.empty() ? "monolithic" : partition;
    fmu_export::FmuInfo info;
    info.fmi_version = o.fmi_version;
    info.model_identifier = "hilsim_" + spec.model + "_" + part;
    info.model_name = "hilsim " + spec.model + (partition.empty() ? "" : ", partition " + partition);
    info.description = partition.empty() ? "hilsim's built-in model '" + spec.model + "', whole"
                                         : "partition '" + partition + "' of hilsim's built-in model '" + spec.model + "'";
    info.hilsim_version = HILSIM_VERSION;
    // Another part or other parameters give another token.
    std::ostringstream token;
    token << "{hilsim-" << spec.model << "-" << part << "-" << std::hex
          << fnv1a64(fmu_export::part_resource_text({spec, ""})) << "}";
    info.token = token.str();
    const std::string path = several ? (fs::path(o.out) / (part + ".fmu")).string() : o.out;
    const fmu_export::ExportedPart exported(spec);
    fmu_export::write_fmu(path, exported, spec, info, runtime_path());
    const models::Subsystem& s = exported.system();
    std::cout << path << ": FMI " << o.fmi_version << ".0 model exchange, '" << info.model_name << "': "
              << s.num_states() << " states, " << s.num_event_indicators() << " event indicators, " << s.num_inputs()
              << " inputs, " << s.num_outputs() << " outputs, " << exported.num_parameters() << " parameters\n";
  }
}

const Registration export_fmu_command{
    {4, "export-fmu", "a built-in model, or one partition of it, as an FMI 2.0/3.0 model-exchange FMU for other tools",
     [](CLI::App& cli) -> Action {
       auto o = std::make_shared<ExportOptions>();
       cli.add_option("--config", o->config, "a run configuration: its model, parameter file and inputs (as start values)");
       cli.add_option("--model", o->model, "a built-in model (instead of --config), e.g. engine");
       cli.add_option("--parameters", o->parameters, "its parameter file (with --model), e.g. configs/params/engine.yaml");
       cli.add_option("--partition", o->partitions,
                      "a partition of the model's partitioned layout (e.g. cyl1); '*' every one, into the folder -o; "
                      "none: the whole model (monolithic)");
       cli.add_option("--fmi", o->fmi_version, "FMI version, 2 (default) or 3")->check(CLI::IsMember({2, 3}));
       cli.add_option("-o,--out", o->out, "the .fmu to write (a folder with --partition '*')")->required();
       return [o] { return export_fmus(*o), 0; };
     }}};

}  // namespace

}  // namespace hilsim::app

// Writing an exported FMU (hilsim export-fmu): its modelDescription.xml for
// FMI 2.0 or 3.0, the part's spec as a resource the FMU's binary reads at
// instantiation, and the .fmu archive with that binary for x86_64 Linux.
#pragma once

#include "hilsim/models/error.hpp"
#include <stdexcept>
#include <string>

#include "hilsim/fmu_export/exported_part.hpp"

namespace hilsim::fmu_export {

// The FMU cannot be written (no runtime binary, an unwritable file).
class ExportError : public ErrorOf<ErrorKind::environment> {
 public:
  using ErrorOf::ErrorOf;
};

// The resource (resources/hilsim_part.txt) that tells the binary what to
// build, and the token the importer must instantiate it with; read back by
// read_part_resource, which throws ExportError naming the file and line of
// what it cannot read.
inline constexpr const char* kPartResource = "hilsim_part.txt";
struct PartResource {
  PartSpec spec;
  std::string token;
};
std::string part_resource_text(const PartResource& resource);
PartResource read_part_resource(const std::string& text, const std::string& file);

struct FmuInfo {
  int fmi_version = 2;           // 2 or 3
  std::string model_identifier;  // the binary's name and modelIdentifier
  std::string model_name;        // e.g. "hilsim engine, partition cyl1"
  std::string description;
  std::string token;             // guid / instantiationToken
  std::string hilsim_version;
};

std::string model_description_xml(const ExportedPart& part, const FmuInfo& info);

// Writes the .fmu at `path`: modelDescription.xml, resources/hilsim_part.txt
// and `runtime` (the FMU binary, built with hilsim) as binaries/<platform>/
// <model_identifier>.so. Throws ExportError.
void write_fmu(const std::string& path, const ExportedPart& part, const PartSpec& spec, const FmuInfo& info,
               const std::string& runtime);

}  // namespace hilsim::fmu_export

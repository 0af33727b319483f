// What FMI 2.0 and FMI 3.0 call the same things, and hilsim's own
// annotation, written down once for the FMU importer (models/fmu) and the
// exporter (models/fmu_export), so that what one writes the other reads.
#pragma once

namespace hilsim::fmi {

// fmiModelDescription's attribute that carries the instantiation token.
constexpr const char* token_attribute(int version) { return version == 2 ? "guid" : "instantiationToken"; }

// The folder under binaries/ of a Linux x86_64 binary.
constexpr const char* linux_platform(int version) { return version == 2 ? "linux64" : "x86_64-linux"; }

// A status as the standard names it (fmi2OK ... fmi2Pending, fmi3OK ... fmi3Fatal).
constexpr const char* status_name(int version, int status) {
  constexpr const char* v2[] = {"fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending"};
  constexpr const char* v3[] = {"fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal"};
  if (version == 2 && status >= 0 && status <= 5) return v2[status];
  if (version == 3 && status >= 0 && status <= 4) return v3[status];
  return "an unknown status";
}

// hilsim's annotation of the outputs that are rates, each with the output
// that is its integral (models::Port::integral), as <Rate output=".."
// integral=".."/> elements in FMI 2's <VendorAnnotations><Tool name="hilsim">
// <hilsim>, FMI 3's <Annotations><Annotation type="hilsim">.
inline constexpr const char* kAnnotationTool = "hilsim";
inline constexpr const char* kRateElement = "Rate";

}  // namespace hilsim::fmi

// modelDescription.xml of an exported part, FMI 2.0 or 3.0 model exchange,
// from its variables (exported_part.hpp): the same order and value
// references the FMU's binary uses.
#include <cstdio>
#include <set>
#include <sstream>

#include "hilsim/models/number_text.hpp"
#include "hilsim/fmu_export/package.hpp"
#include "hilsim/models/fmi_dialect.hpp"

namespace hilsim::fmu_export {

namespace {

std::string escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

const char* causality(Kind k) {
  switch (k) {
    case Kind::time: return "independent";
    case Kind::parameter: return "parameter";
    case Kind::input: return "input";
    case Kind::output: return "output";
    default: return "local";
  }
}

}  // namespace

std::string model_description_xml(const ExportedPart& part, const FmuInfo& info) {
  const bool v2 = info.fmi_version == 2;
  const auto& vars = part.variables();
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription fmiVersion=\"" << (v2 ? "2.0" : "3.0")
    << "\" modelName=\"" << escaped(info.model_name) << "\" " << fmi::token_attribute(info.fmi_version) << "=\""
    << escaped(info.token) << "\" description=\"" << escaped(info.description) << "\" generationTool=\"hilsim "
    << escaped(info.hilsim_version) << "\" variableNamingConvention=\"flat\"";
  if (v2) x << " numberOfEventIndicators=\"" << part.system().num_event_indicators() << "\"";
  x << ">\n  <ModelExchange modelIdentifier=\"" << escaped(info.model_identifier) << "\"";
  // Every accepted step is announced: the binary tracks the indicators' sides there to tell which crossed.
  if (v2)
    x << " completedIntegratorStepNotNeeded=\"false\" canBeInstantiatedOnlyOncePerProcess=\"false\""
         " canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\""
         " providesDirectionalDerivative=\"false\"/>\n";
  else
    x << " needsCompletedIntegratorStep=\"true\" canBeInstantiatedOnlyOncePerProcess=\"false\""
         " canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\" providesDirectionalDerivatives=\"false\""
         " providesAdjointDerivatives=\"false\" providesPerElementDependencies=\"false\""
         " providesEvaluateDiscreteStates=\"false\"/>\n";
  std::set<std::string> units;
  for (const Variable& v : vars) units.insert(v.unit);
  x << "  <UnitDefinitions>\n";
  for (const std::string& u : units) x << "    <Unit name=\"" << escaped(u) << "\"/>\n";
  x << "  </UnitDefinitions>\n"
       "  <LogCategories>\n"
       "    <Category name=\"logEvents\" description=\"event updates and which indicators crossed\"/>\n"
       "    <Category name=\"logStatusError\" description=\"why a call returned Error (always sent)\"/>\n"
       "  </LogCategories>\n"
       "  <DefaultExperiment startTime=\"0\" stopTime=\"1\"/>\n";
  // Which outputs are rates with an integral beside them (Port::integral):
  // hilsim's coupling passes their step mean across partitions.
  std::ostringstream rates;
  for (const Variable& v : vars)
    if (!v.integral.empty())
      rates << "      <" << fmi::kRateElement << " output=\"" << escaped(v.name) << "\" integral=\"" << escaped(v.integral)
            << "\"/>\n";
  if (v2 && !rates.str().empty())
    x << "  <VendorAnnotations>\n    <Tool name=\"" << fmi::kAnnotationTool << "\">\n     <" << fmi::kAnnotationTool << ">\n"
      << rates.str() << "     </" << fmi::kAnnotationTool << ">\n    </Tool>\n  </VendorAnnotations>\n";

  x << "  <ModelVariables>\n";
  std::vector<std::uint32_t> state_vr(part.system().num_states());
  for (const Variable& v : vars)
    if (v.kind == Kind::state) state_vr[v.index] = v.vr;
  for (const Variable& v : vars) {
    const char* variability = v.kind == Kind::parameter ? "fixed" : "continuous";
    x << (v2 ? "    <ScalarVariable" : "    <Float64") << " name=\"" << escaped(v.name) << "\" valueReference=\""
      << v.vr << "\"";
    if (!v.description.empty()) x << " description=\"" << escaped(v.description) << "\"";
    x << " causality=\"" << causality(v.kind) << "\" variability=\"" << variability << "\"";
    if (v.kind == Kind::parameter) x << " initial=\"exact\"";
    else if (v.kind != Kind::time && v.kind != Kind::input) x << " initial=\"calculated\"";
    std::ostringstream type;
    type << " unit=\"" << escaped(v.unit) << "\"";
    if (v.kind == Kind::state) type << " nominal=\"" << exact(v.nominal) << "\"";
    if (v.min) type << " min=\"" << exact(*v.min) << "\" max=\"" << exact(*v.max) << "\"";
    if (v.kind == Kind::parameter || v.kind == Kind::input) type << " start=\"" << exact(v.start) << "\"";
    if (v.kind == Kind::derivative) type << " derivative=\"" << state_vr[v.index] + (v2 ? 1 : 0) << "\"";  // FMI 2: an index
    if (v2) x << ">\n      <Real" << type.str() << "/>\n    </ScalarVariable>\n";
    else x << type.str() << "/>\n";
  }
  x << "  </ModelVariables>\n  <ModelStructure>\n";
  // FMI 2 refers to variables by 1-based index in ModelVariables, FMI 3 by value reference.
  auto unknown = [&](const char* element, const Variable& v) {
    if (v2) x << "      <Unknown index=\"" << v.vr + 1 << "\"/>\n";
    else x << "    <" << element << " valueReference=\"" << v.vr << "\"/>\n";
  };
  auto group = [&](const char* v2_group, const char* v3_element, auto wanted) {
    bool any = false;
    for (const Variable& v : vars) any = any || wanted(v);
    if (!any) return;
    if (v2) x << "    <" << v2_group << ">\n";
    for (const Variable& v : vars)
      if (wanted(v)) unknown(v3_element, v);
    if (v2) x << "    </" << v2_group << ">\n";
  };
  group("Outputs", "Output", [](const Variable& v) { return v.kind == Kind::output; });
  group("Derivatives", "ContinuousStateDerivative", [](const Variable& v) { return v.kind == Kind::derivative; });
  group("InitialUnknowns", "InitialUnknown", [](const Variable& v) {
    return v.kind == Kind::output || v.kind == Kind::state || v.kind == Kind::derivative;
  });
  if (!v2) group("", "EventIndicator", [](const Variable& v) { return v.kind == Kind::indicator; });
  x << "  </ModelStructure>\n";
  if (!v2 && !rates.str().empty())
    x << "  <Annotations>\n    <Annotation type=\"" << fmi::kAnnotationTool << "\">\n" << rates.str()
      << "    </Annotation>\n  </Annotations>\n";
  x << "</fmiModelDescription>\n";
  return x.str();
}

}  // namespace hilsim::fmu_export

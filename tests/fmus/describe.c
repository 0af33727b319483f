/* Writes a test model's modelDescription.xml, FMI 2.0 or FMI 3.0, from its
 * table (model.h), so that the variables, value references, starts, units
 * and the model structure are written down once, in the model's C file.
 * Built once per model, linked with it; the build runs
 *   describe-<Model> 2|3 OUTPUT.xml
 * A dependency on a variable that is no input or state, or a unit it does
 * not know, fails the build. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "instance.h"

/* The units the models use, with their SI base-unit exponents and factor
 * (FMI's BaseUnit; 0: a factor of 1). */
static const struct {
  const char* name;
  int kg, m, s, rad;
  double factor;
} units[] = {
    {"1", 0, 0, 0, 0, 0},     {"s", 0, 0, 1, 0, 0},     {"1/s", 0, 0, -1, 0, 0},    {"m", 0, 1, 0, 0, 0},
    {"m/s", 0, 1, -1, 0, 0},  {"m/s2", 0, 1, -2, 0, 0}, {"Pa", 1, -1, -2, 0, 0},    {"Pa/s", 1, -1, -3, 0, 0},
    {"kg/s", 1, 0, -1, 0, 0}, {"%", 0, 0, 0, 0, 0.01},  {"deg", 0, 0, 0, 1, 0.017453292519943295},
};
enum { N_UNITS = sizeof units / sizeof units[0] };

static const hs_model* model = &hs_this_model;
static int fmi; /* 2 or 3 */
static FILE* out;

static void die(const char* what, const char* name) {
  fprintf(stderr, "describe %s: %s '%s'\n", model->name, what, name);
  exit(1);
}

/* ` name="value"`, the value escaped. */
static void attr(const char* name, const char* value) {
  fprintf(out, " %s=\"", name);
  for (const char* c = value; *c; ++c) {
    switch (*c) {
      case '&': fputs("&amp;", out); break;
      case '<': fputs("&lt;", out); break;
      case '>': fputs("&gt;", out); break;
      case '"': fputs("&quot;", out); break;
      default: fputc(*c, out);
    }
  }
  fputc('"', out);
}

/* The shortest of %.15g, %.16g, %.17g that reads back as `value`. */
static void attr_number(const char* name, double value) {
  char text[32];
  for (int digits = 15; digits <= 17; ++digits) {
    snprintf(text, sizeof text, "%.*g", digits, value);
    if (strtod(text, NULL) == value) break;
  }
  attr(name, text);
}

/* Whether the FMU of this version has variable i: FMI 2 lacks the types only FMI 3 has. */
static bool described(size_t i) { return fmi == 3 || model->variables[i].type <= HS_STRING; }

/* FMI 2 names a variable by its 1-based position among those described
 * (time is the first), FMI 3 by its value reference. */
static int ref(size_t i) {
  if (fmi == 3) return (int)i + 1;
  int position = 2;
  for (size_t j = 0; j < i; ++j) position += described(j);
  return position;
}

static size_t index_of(const char* name, size_t length) {
  for (size_t i = 0; i < model->n_variables; ++i)
    if (strlen(model->variables[i].name) == length && strncmp(model->variables[i].name, name, length) == 0)
      return i;
  char copy[64];
  snprintf(copy, sizeof copy, "%.*s", (int)length, name);
  die("depends on an unknown variable", copy);
  return 0;
}

/* ` dependencies="..."` from the names in `depends`; none when NULL. */
static void dependencies(const char* depends) {
  if (!depends) return;
  char list[256] = "";
  for (const char* p = depends; *p;) {
    size_t length = strcspn(p, " ");
    if (length) {
      size_t i = index_of(p, length);
      const hs_variable* known = &model->variables[i];
      if (known->kind != HS_INPUT && known->state == 0) die("depends on neither an input nor a state", known->name);
      if (!described(i)) die("depends on a variable FMI 2 has no type for", known->name);
      snprintf(list + strlen(list), sizeof list - strlen(list), "%s%d", *list ? " " : "", ref(i));
    }
    p += length + (p[length] == ' ');
  }
  attr("dependencies", list);
}

static void unit_definitions(void) {
  bool used[N_UNITS] = {false};
  used[1] = true; /* s, of time */
  for (size_t i = 0; i < model->n_variables; ++i) {
    const char* unit = model->variables[i].unit;
    if (!unit) continue;
    size_t u = 0;
    while (u < N_UNITS && strcmp(units[u].name, unit) != 0) ++u;
    if (u == N_UNITS) die("uses a unit describe.c does not define", unit);
    used[u] = true;
  }
  fputs("  <UnitDefinitions>\n", out);
  for (size_t u = 0; u < N_UNITS; ++u) {
    if (!used[u]) continue;
    fputs("    <Unit", out);
    attr("name", units[u].name);
    fputs("><BaseUnit", out);
    if (units[u].kg) fprintf(out, " kg=\"%d\"", units[u].kg);
    if (units[u].m) fprintf(out, " m=\"%d\"", units[u].m);
    if (units[u].s) fprintf(out, " s=\"%d\"", units[u].s);
    if (units[u].rad) fprintf(out, " rad=\"%d\"", units[u].rad);
    if (units[u].factor) fprintf(out, " factor=\"%.17g\"", units[u].factor);
    fputs("/></Unit>\n", out);
  }
  fputs("  </UnitDefinitions>\n", out);
}

static const char* causality(const hs_variable* v) {
  switch (v->kind) {
    case HS_PARAMETER: return "parameter";
    case HS_INPUT: return "input";
    case HS_OUTPUT: return "output";
    case HS_LOCAL: return "local";
  }
  return "?";
}

static const char* variability(const hs_variable* v) {
  if (v->kind == HS_PARAMETER) return "fixed";
  return hs_continuous(v) ? "continuous" : "discrete";
}

/* Parameters, inputs and exact states have a start; the FMU calculates the rest. */
static bool has_start(const hs_variable* v) { return v->kind == HS_PARAMETER || v->kind == HS_INPUT || v->exact; }

/* The start attribute; FMI 3 writes String and Binary starts as a <Start value="..."/> element instead. */
static void start(const hs_variable* v) {
  if (!has_start(v)) return;
  char text[32] = "";
  switch (v->type) {
    case HS_REAL: attr_number("start", v->start); return;
    case HS_BOOLEAN: attr("start", v->start != 0.0 ? "true" : "false"); return;
    case HS_STRING:
      if (fmi == 2) attr("start", v->start_text ? v->start_text : "");
      return;
    case HS_BINARY: return;
    case HS_FLOAT32: snprintf(text, sizeof text, "%.9g", (float)v->start); break;
    case HS_UINT8: case HS_UINT16: case HS_UINT32: case HS_UINT64:
      snprintf(text, sizeof text, "%llu", (unsigned long long)v->start);
      break;
    case HS_INTEGER: case HS_INT8: case HS_INT16: case HS_INT64:
      snprintf(text, sizeof text, "%lld", (long long)v->start);
      break;
  }
  attr("start", text);
}

/* The type's attributes: unit, limits, nominal, start, derivative, reinit. */
static void type_attributes(const hs_variable* v) {
  if (v->unit) attr("unit", v->unit);
  if (v->min) attr("min", v->min);
  if (v->max) attr("max", v->max);
  if (v->state) attr("nominal", "1");
  start(v);
  if (v->derivative) {
    for (size_t i = 0; i < model->n_variables; ++i)
      if (model->variables[i].state == v->derivative) fprintf(out, " derivative=\"%d\"", ref(i));
  }
  if (v->reinit) attr("reinit", "true");
}

static const char* type_element(hs_type type) {
  switch (type) {
    case HS_REAL: return fmi == 2 ? "Real" : "Float64";
    case HS_INTEGER: return fmi == 2 ? "Integer" : "Int32";
    case HS_BOOLEAN: return "Boolean";
    case HS_STRING: return "String";
    case HS_FLOAT32: return "Float32";
    case HS_INT8: return "Int8";
    case HS_UINT8: return "UInt8";
    case HS_INT16: return "Int16";
    case HS_UINT16: return "UInt16";
    case HS_UINT32: return "UInt32";
    case HS_INT64: return "Int64";
    case HS_UINT64: return "UInt64";
    case HS_BINARY: return "Binary";
  }
  return "?";
}

static void variable(const hs_variable* v, int vr) {
  fputs(fmi == 2 ? "    <ScalarVariable" : "    <", out);
  if (fmi == 3) fputs(type_element(v->type), out);
  attr("name", v->name);
  fprintf(out, " valueReference=\"%d\"", vr);
  attr("description", v->description);
  attr("causality", causality(v));
  attr("variability", variability(v));
  if (v->kind != HS_INPUT) attr("initial", has_start(v) ? "exact" : "calculated");
  if (fmi == 2) {
    fprintf(out, ">\n      <%s", type_element(v->type));
    type_attributes(v);
    fputs("/>\n    </ScalarVariable>\n", out);
  } else if (has_start(v) && (v->type == HS_STRING || v->type == HS_BINARY)) {
    type_attributes(v);
    fputs(">\n      <Start", out);
    attr("value", v->start_text ? v->start_text : "");
    fprintf(out, "/>\n    </%s>\n", type_element(v->type));
  } else {
    type_attributes(v);
    fputs("/>\n", out);
  }
}

static void model_variables(void) {
  fputs("  <ModelVariables>\n", out);
  if (fmi == 2)
    fputs("    <ScalarVariable name=\"time\" valueReference=\"0\" description=\"simulation time\" "
          "causality=\"independent\" variability=\"continuous\">\n      <Real unit=\"s\"/>\n    </ScalarVariable>\n",
          out);
  else
    fputs("    <Float64 name=\"time\" valueReference=\"0\" description=\"simulation time\" causality=\"independent\" "
          "variability=\"continuous\" unit=\"s\"/>\n",
          out);
  for (size_t i = 0; i < model->n_variables; ++i)
    if (described(i)) variable(&model->variables[i], (int)i + 1);
  fputs("  </ModelVariables>\n", out);
}

static void unknown(const char* element, size_t i, bool with_dependencies) {
  fprintf(out, fmi == 2 ? "      <%s index=\"%d\"" : "    <%s valueReference=\"%d\"", element, ref(i));
  if (with_dependencies) dependencies(model->variables[i].depends);
  fputs("/>\n", out);
}

/* FMI 2 groups the unknowns in Outputs, Derivatives, InitialUnknowns; FMI 3
 * lists Output, ContinuousStateDerivative, InitialUnknown, EventIndicator.
 * Derivatives and indicators go in vector order (which defines x and z). */
static void model_structure(void) {
  const hs_variable* vars = model->variables;
  size_t n = model->n_variables, n_states = hs_count_states(model), n_indicators = hs_count_indicators(model);
  fputs("  <ModelStructure>\n", out);
  if (fmi == 2) fputs("    <Outputs>\n", out);
  for (size_t i = 0; i < n; ++i)
    if (vars[i].kind == HS_OUTPUT && described(i)) unknown(fmi == 2 ? "Unknown" : "Output", i, true);
  if (fmi == 2) fputs("    </Outputs>\n", out);
  if (fmi == 2 && n_states) fputs("    <Derivatives>\n", out);
  for (size_t k = 1; k <= n_states; ++k)
    for (size_t i = 0; i < n; ++i)
      if (vars[i].derivative == (int)k) unknown(fmi == 2 ? "Unknown" : "ContinuousStateDerivative", i, true);
  if (fmi == 2 && n_states) fputs("    </Derivatives>\n", out);
  bool initial_unknowns = false;
  for (size_t i = 0; i < n; ++i) {
    const hs_variable* v = &vars[i];
    if ((v->kind != HS_OUTPUT && !v->state && !v->derivative) || v->exact || !described(i)) continue;  /* exact: known */
    if (fmi == 2 && !initial_unknowns) fputs("    <InitialUnknowns>\n", out);
    initial_unknowns = true;
    unknown(fmi == 2 ? "Unknown" : "InitialUnknown", i, false);
  }
  if (fmi == 2 && initial_unknowns) fputs("    </InitialUnknowns>\n", out);
  if (fmi == 3)
    for (size_t k = 1; k <= n_indicators; ++k)
      for (size_t i = 0; i < n; ++i)
        if (vars[i].indicator == (int)k) unknown("EventIndicator", i, true);
  fputs("  </ModelStructure>\n", out);
}

int main(int argc, char** argv) {
  if (argc != 3 || (strcmp(argv[1], "2") != 0 && strcmp(argv[1], "3") != 0)) {
    fprintf(stderr, "usage: %s 2|3 OUTPUT.xml\n", argv[0]);
    return 2;
  }
  fmi = argv[1][0] - '0';
  out = fopen(argv[2], "w");
  if (!out) die("cannot write", argv[2]);
  fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription", out);
  attr("fmiVersion", fmi == 2 ? "2.0" : "3.0");
  attr("modelName", model->name);
  attr(fmi == 2 ? "guid" : "instantiationToken", model->token);
  attr("description", model->description);
  attr("generationTool", "hilsim tests/fmus");
  attr("variableNamingConvention", "structured");
  if (fmi == 2) fprintf(out, " numberOfEventIndicators=\"%zu\"", hs_count_indicators(model));
  fputs(">\n  <ModelExchange", out);
  attr("modelIdentifier", model->name);
  const char* steps = model->step ? "true" : "false";
  if (fmi == 2)
    fprintf(out,
            " canNotUseMemoryManagementFunctions=\"false\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\""
            " providesDirectionalDerivative=\"false\" completedIntegratorStepNotNeeded=\"%s\""
            " canBeInstantiatedOnlyOncePerProcess=\"false\"/>\n",
            model->step ? "false" : "true");
  else
    fprintf(out,
            " canBeInstantiatedOnlyOncePerProcess=\"false\" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\""
            " providesDirectionalDerivatives=\"false\" providesAdjointDerivatives=\"false\""
            " providesPerElementDependencies=\"false\" needsCompletedIntegratorStep=\"%s\""
            " providesEvaluateDiscreteStates=\"false\"/>\n",
            steps);
  unit_definitions();
  fputs("  <LogCategories>\n"
        "    <Category name=\"logEvents\" description=\"event updates (debug logging)\"/>\n"
        "    <Category name=\"logStatusError\" description=\"why a call returned Error (always sent)\"/>\n"
        "  </LogCategories>\n",
        out);
  fprintf(out, "  <DefaultExperiment startTime=\"0\"");
  attr_number("stopTime", model->stop_time);
  fputs("/>\n", out);
  model_variables();
  model_structure();
  fputs("</fmiModelDescription>\n", out);
  if (fclose(out) != 0) die("cannot write", argv[2]);
  return 0;
}

/* The one interface between a test model and everything around it.
 *
 * A model is a plain C struct of its variables plus one const hs_model that
 * describes them (hs_variable: name, type, causality, start, unit, where
 * the value lives in the struct) and computes them (initialize, calculate,
 * derivatives, event). instance.c runs it through the FMI state machine,
 * fmi2_frame.c and fmi3_frame.c put that behind the FMI 2.0 and FMI 3.0
 * model-exchange APIs, and describe.c writes its modelDescription.xml, so
 * that the C file is the only place a model is written down. Each model's
 * C file defines `const hs_model hs_this_model`.
 *
 * Value references: variable i of the table has valueReference i + 1; 0 is
 * the independent variable `time`. The FMI 2 FMU leaves out the variables of
 * the types only FMI 3 has (their value references stay unused). The number of continuous states and of
 * event indicators is that of the variables marked `state` and `indicator`.
 *
 * A model's functions see only its own struct (no global mutable state):
 * instances are independent and may run on different threads. */
#ifndef HILSIM_TEST_FMU_MODEL_H
#define HILSIM_TEST_FMU_MODEL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

typedef enum {
  HS_REAL,     /* a double member; FMI 2 Real, FMI 3 Float64 */
  HS_INTEGER,  /* an int32_t member; FMI 2 Integer, FMI 3 Int32 */
  HS_BOOLEAN,  /* a bool member; FMI 2 Boolean, FMI 3 Boolean */
  HS_STRING,   /* an hs_string member; FMI 2 and FMI 3 String */
  /* FMI 3 only: a variable of these types is left out of the model's FMI 2 FMU. */
  HS_FLOAT32,  /* float */
  HS_INT8,     /* int8_t, and so on for the rest */
  HS_UINT8,
  HS_INT16,
  HS_UINT16,
  HS_UINT32,
  HS_INT64,
  HS_UINT64,
  HS_BINARY,   /* an hs_binary member */
} hs_type;

/* Text and bytes in members of a fixed size, so that an instance's memory is
 * all allocated when it is made; a longer value is refused when set. */
typedef struct {
  char text[64]; /* NUL-terminated */
} hs_string;
typedef struct {
  size_t size;
  unsigned char bytes[32];
} hs_binary;

typedef enum {
  HS_PARAMETER, /* fixed, start exact: settable until exitInitializationMode */
  HS_INPUT,     /* start exact: a Real or Float32 one is continuous, others discrete */
  HS_OUTPUT,    /* calculated */
  HS_LOCAL,     /* calculated: states, derivatives, event indicators */
} hs_kind;

typedef struct {
  const char* name;
  const char* description;
  hs_type type;
  hs_kind kind;
  size_t offset;           /* offsetof(the model's struct, the member) */
  double start;            /* numbers: parameters, inputs and exact states (Boolean: 0 or 1) */
  const char* start_text;  /* String: the start ("" when NULL); Binary: its bytes in hex digits */
  const char* unit;        /* Real only, one describe.c knows; NULL: none */
  const char* min;         /* Real only: the declared limits, as written; NULL: none */
  const char* max;
  bool discrete;           /* a Real or Float32 output that changes only at events */
  int state;               /* k > 0: the continuous state x[k - 1] */
  /* A state with initial="exact": `start` is its initial value, which the
   * importer may set as it sets a parameter (the Reference FMUs' h and v). */
  bool exact;
  int derivative;          /* k > 0: der(x[k - 1]) */
  int indicator;           /* k > 0: the event indicator z[k - 1] */
  bool reinit;             /* a state the event update may reset */
  /* Outputs and derivatives: the inputs and states they depend on, names
   * separated by spaces ("" none); NULL: all. */
  const char* depends;
} hs_variable;

/* What the model tells its importer after an event update. */
typedef struct {
  bool states_changed;     /* valuesOfContinuousStatesChanged */
  bool next_time_defined;  /* a time event is scheduled at next_time */
  double next_time;
  bool terminate;          /* terminateSimulation: the model asks to end the run */
} hs_event;

/* How a model reports why it failed: through the importer's logger,
 * log->error(log->instance, printf format, ...). */
typedef struct {
  void (*error)(void* instance, const char* format, ...) __attribute__((format(printf, 2, 3)));
  void* instance;
} hs_log;

typedef struct {
  const char* name;         /* modelName and modelIdentifier */
  const char* description;
  const char* token;        /* FMI 2 guid, FMI 3 instantiationToken */
  double stop_time;         /* DefaultExperiment */
  size_t size;              /* of the model's struct (allocated zeroed) */
  const hs_variable* variables;
  size_t n_variables;
  /* Initialization Mode: the calculated variables (states, discrete
   * outputs, the first time event) from the parameters; idempotent. False,
   * after log->error(...) saying why, for parameters it cannot run with. */
  bool (*initialize)(void* m, double time, const hs_log* log);
  /* Outputs and event indicators from time, states, inputs and
   * parameters. NULL: nothing to calculate. */
  void (*calculate)(void* m, double time);
  /* The derivative members from time, states, inputs and parameters; false,
   * after log->error(...) saying why, when they cannot be computed. NULL:
   * the model has no continuous states. */
  bool (*derivatives)(void* m, double time, const hs_log* log);
  /* Event Mode: the discrete update at a time or state event (also the
   * initial one after initialization). NULL: the model has no events. */
  void (*event)(void* m, double time, hs_event* event);
  /* After each completed integrator step (completedIntegratorStep): true
   * to ask for an event now (a step event). NULL: the model needs no call
   * (completedIntegratorStepNotNeeded / needsCompletedIntegratorStep). */
  bool (*step)(void* m, double time);
} hs_model;

extern const hs_model hs_this_model;

#endif

/* See instance.h. Which call is allowed in which mode follows the
 * model-exchange state machines of FMI 2.0 and FMI 3.0; where the two differ
 * or leave it open, the more permissive rule is taken (the nominals in
 * Instantiated, SetTime in Event Mode). */
#include "instance.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

enum {
  ANY_MODE = HS_INSTANTIATED | HS_INITIALIZATION | HS_EVENT_MODE | HS_CONTINUOUS_TIME | HS_TERMINATED | HS_FAILED,
  READABLE = HS_INITIALIZATION | HS_EVENT_MODE | HS_CONTINUOUS_TIME | HS_TERMINATED | HS_FAILED,
};

static const char* mode_name(hs_mode mode) {
  switch (mode) {
    case HS_INSTANTIATED: return "Instantiated";
    case HS_INITIALIZATION: return "Initialization Mode";
    case HS_EVENT_MODE: return "Event Mode";
    case HS_CONTINUOUS_TIME: return "Continuous-Time Mode";
    case HS_TERMINATED: return "Terminated";
    case HS_FAILED: return "the error state";
  }
  return "?";
}

static const char* type_name(hs_type type) {
  switch (type) {
    case HS_REAL: return "Real (Float64)";
    case HS_INTEGER: return "Integer (Int32)";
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

/* The size of one value in the arrays hs_get and hs_set take: the member's
 * for numbers, a pointer for String (Binary has functions of its own). */
static size_t value_size(hs_type type) {
  switch (type) {
    case HS_REAL: return sizeof(double);
    case HS_INTEGER: return sizeof(int32_t);
    case HS_BOOLEAN: return sizeof(bool);
    case HS_FLOAT32: return sizeof(float);
    case HS_INT8: case HS_UINT8: return 1;
    case HS_INT16: case HS_UINT16: return 2;
    case HS_UINT32: return 4;
    case HS_INT64: case HS_UINT64: return 8;
    case HS_STRING: case HS_BINARY: break;
  }
  return sizeof(const char*);
}

/* Binary start values are written in hex digits, two a byte. */
static void read_hex(const char* hex, hs_binary* out) {
  out->size = 0;
  for (const char* c = hex ? hex : ""; c[0] && c[1] && out->size < sizeof out->bytes; c += 2) {
    unsigned byte;
    if (sscanf(c, "%2x", &byte) != 1) break;
    out->bytes[out->size++] = (unsigned char)byte;
  }
}

static void* member(const hs_instance* instance, const hs_variable* v) {
  return (char*)instance->data + v->offset;
}

bool hs_continuous(const hs_variable* v) { return (v->type == HS_REAL || v->type == HS_FLOAT32) && !v->discrete; }

size_t hs_count_states(const hs_model* model) {
  size_t n = 0;
  for (size_t i = 0; i < model->n_variables; ++i) n += model->variables[i].state > 0;
  return n;
}

size_t hs_count_indicators(const hs_model* model) {
  size_t n = 0;
  for (size_t i = 0; i < model->n_variables; ++i) n += model->variables[i].indicator > 0;
  return n;
}

static void vfail(hs_instance* instance, const char* fn, const char* format, va_list args) {
  char message[512];
  int head = snprintf(message, sizeof message, "%s: ", fn);
  vsnprintf(message + head, sizeof message - (size_t)head, format, args);
  instance->mode = HS_FAILED;
  instance->emit(instance, true, "logStatusError", message);
}

hs_status hs_fail(hs_instance* instance, const char* fn, const char* format, ...) {
  if (!instance) return HS_STATUS_ERROR;
  va_list args;
  va_start(args, format);
  vfail(instance, fn, format, args);
  va_end(args);
  return HS_STATUS_ERROR;
}

static void debug(hs_instance* instance, const char* format, ...) __attribute__((format(printf, 2, 3)));
static void debug(hs_instance* instance, const char* format, ...) {
  if (!instance->log_events) return;
  char message[512];
  va_list args;
  va_start(args, format);
  vsnprintf(message, sizeof message, format, args);
  va_end(args);
  instance->emit(instance, false, "logEvents", message);
}

/* The model's failure, reported as one of the running FMI function. */
static void model_error(void* instance, const char* format, ...) __attribute__((format(printf, 2, 3)));
static void model_error(void* instance, const char* format, ...) {
  hs_instance* i = instance;
  va_list args;
  va_start(args, format);
  vfail(i, i->fn, format, args);
  va_end(args);
}

/* Whether `fn` may run in the current mode; if not, it fails. */
static bool allowed(hs_instance* instance, const char* fn, unsigned modes) {
  if (!instance) return false;
  instance->fn = fn;
  if (instance->mode & modes) return true;
  hs_fail(instance, fn, "not allowed in %s", mode_name(instance->mode));
  return false;
}

/* The calculated variables from the knowns: in Initialization Mode first
 * those the parameters determine (states, discrete outputs). A model's
 * failure is logged by model_error, which fails the instance. */
static hs_status calculate(hs_instance* instance) {
  const hs_model* model = instance->model;
  if (instance->mode == HS_INITIALIZATION && model->initialize &&
      !model->initialize(instance->data, instance->time, &instance->log))
    return HS_STATUS_ERROR;
  if (model->calculate) model->calculate(instance->data, instance->time);
  return HS_STATUS_OK;
}

static hs_status derivatives(hs_instance* instance) {
  if (calculate(instance)) return HS_STATUS_ERROR;
  const hs_model* model = instance->model;
  if (model->derivatives && !model->derivatives(instance->data, instance->time, &instance->log))
    return HS_STATUS_ERROR;
  return HS_STATUS_OK;
}

static hs_status check_count(hs_instance* instance, const char* fn, size_t n, size_t expected, const char* what) {
  if (n == expected) return HS_STATUS_OK;
  return hs_fail(instance, fn, "%zu %s asked for, the model has %zu", n, what, expected);
}

static void apply_start_values(hs_instance* instance) {
  memset(instance->data, 0, instance->model->size);
  for (size_t i = 0; i < instance->model->n_variables; ++i) {
    const hs_variable* v = &instance->model->variables[i];
    if (v->kind != HS_PARAMETER && v->kind != HS_INPUT && !v->exact) continue;
    void* p = member(instance, v);
    switch (v->type) {
      case HS_REAL: *(double*)p = v->start; break;
      case HS_INTEGER: *(int32_t*)p = (int32_t)v->start; break;
      case HS_BOOLEAN: *(bool*)p = v->start != 0.0; break;
      case HS_STRING:
        snprintf(((hs_string*)p)->text, sizeof(hs_string), "%s", v->start_text ? v->start_text : "");
        break;
      case HS_FLOAT32: *(float*)p = (float)v->start; break;
      case HS_INT8: *(int8_t*)p = (int8_t)v->start; break;
      case HS_UINT8: *(uint8_t*)p = (uint8_t)v->start; break;
      case HS_INT16: *(int16_t*)p = (int16_t)v->start; break;
      case HS_UINT16: *(uint16_t*)p = (uint16_t)v->start; break;
      case HS_UINT32: *(uint32_t*)p = (uint32_t)v->start; break;
      case HS_INT64: *(int64_t*)p = (int64_t)v->start; break;
      case HS_UINT64: *(uint64_t*)p = (uint64_t)v->start; break;
      case HS_BINARY: read_hex(v->start_text, p); break;
    }
  }
  instance->time = 0.0;
  instance->mode = HS_INSTANTIATED;
}

void hs_init(hs_instance* instance, const hs_model* model, void* data, const char* name, hs_emit* emit,
             bool logging_on) {
  instance->model = model;
  instance->data = data;
  instance->name = name;
  instance->fn = "";
  instance->log_events = logging_on;
  instance->emit = emit;
  instance->log.error = model_error;
  instance->log.instance = instance;
  apply_start_values(instance);
}

hs_status hs_unsupported(hs_instance* instance, const char* fn) {
  return hs_fail(instance, fn, "not supported by this FMU (model exchange only; no FMU state, partial derivatives, "
                               "clocks or configuration mode)");
}

hs_status hs_set_debug_logging(hs_instance* instance, const char* fn, bool on, size_t n,
                               const char* const categories[]) {
  if (!allowed(instance, fn, ANY_MODE)) return HS_STATUS_ERROR;
  bool events = n == 0;
  for (size_t i = 0; i < n; ++i) {
    if (strcmp(categories[i], "logEvents") == 0)
      events = true;
    else if (strcmp(categories[i], "logStatusError") != 0)
      return hs_fail(instance, fn, "unknown log category '%s' (logEvents, logStatusError)", categories[i]);
  }
  instance->log_events = on && events;
  return HS_STATUS_OK;
}

hs_status hs_reset(hs_instance* instance, const char* fn) {
  if (!allowed(instance, fn, ANY_MODE)) return HS_STATUS_ERROR;
  apply_start_values(instance);
  return HS_STATUS_OK;
}

hs_status hs_set_start_time(hs_instance* instance, const char* fn, double start_time) {
  if (!allowed(instance, fn, HS_INSTANTIATED)) return HS_STATUS_ERROR;
  instance->time = start_time;
  return HS_STATUS_OK;
}

/* The state machine's plain moves: from one of `from` to `to`. */
static hs_status move(hs_instance* instance, const char* fn, unsigned from, hs_mode to) {
  if (!allowed(instance, fn, from)) return HS_STATUS_ERROR;
  instance->mode = to;
  return HS_STATUS_OK;
}

hs_status hs_enter_initialization(hs_instance* instance, const char* fn) {
  return move(instance, fn, HS_INSTANTIATED, HS_INITIALIZATION);
}

hs_status hs_enter_event_mode(hs_instance* instance, const char* fn) {
  return move(instance, fn, HS_CONTINUOUS_TIME, HS_EVENT_MODE);
}

hs_status hs_enter_continuous_time(hs_instance* instance, const char* fn) {
  return move(instance, fn, HS_EVENT_MODE, HS_CONTINUOUS_TIME);
}

hs_status hs_terminate(hs_instance* instance, const char* fn) {
  return move(instance, fn, HS_EVENT_MODE | HS_CONTINUOUS_TIME, HS_TERMINATED);
}

hs_status hs_exit_initialization(hs_instance* instance, const char* fn) {
  if (!allowed(instance, fn, HS_INITIALIZATION)) return HS_STATUS_ERROR;
  if (calculate(instance)) return HS_STATUS_ERROR;
  instance->mode = HS_EVENT_MODE;
  return HS_STATUS_OK;
}

hs_status hs_update_discrete_states(hs_instance* instance, const char* fn, hs_event* event) {
  memset(event, 0, sizeof *event);
  if (!allowed(instance, fn, HS_EVENT_MODE)) return HS_STATUS_ERROR;
  if (instance->model->event) instance->model->event(instance->data, instance->time, event);
  if (event->next_time_defined)
    debug(instance, "event at t = %.17g: states %s, next time event at t = %.17g", instance->time,
          event->states_changed ? "changed" : "unchanged", event->next_time);
  else
    debug(instance, "event at t = %.17g: states %s", instance->time, event->states_changed ? "changed" : "unchanged");
  return HS_STATUS_OK;
}

hs_status hs_completed_integrator_step(hs_instance* instance, const char* fn, bool* enter_event) {
  *enter_event = false;
  if (!allowed(instance, fn, HS_CONTINUOUS_TIME)) return HS_STATUS_ERROR;
  if (instance->model->step) *enter_event = instance->model->step(instance->data, instance->time);
  return HS_STATUS_OK;
}

hs_status hs_set_time(hs_instance* instance, const char* fn, double time) {
  if (!allowed(instance, fn, HS_EVENT_MODE | HS_CONTINUOUS_TIME)) return HS_STATUS_ERROR;
  instance->time = time;
  return HS_STATUS_OK;
}

/* The member of x[k], der(x[k]) or z[k] (the variables say their 1-based
 * position in each vector). */
static double* vector_member(hs_instance* instance, hs_vector which, size_t k) {
  for (size_t i = 0; i < instance->model->n_variables; ++i) {
    const hs_variable* v = &instance->model->variables[i];
    int position = which == HS_INDICATORS ? v->indicator : which == HS_DERIVATIVES ? v->derivative : v->state;
    if (position == (int)k + 1) return member(instance, v);
  }
  return NULL; /* not reached for k below the count */
}

hs_status hs_set_states(hs_instance* instance, const char* fn, const double x[], size_t n) {
  if (!allowed(instance, fn, HS_CONTINUOUS_TIME)) return HS_STATUS_ERROR;
  if (check_count(instance, fn, n, hs_count_states(instance->model), "states")) return HS_STATUS_ERROR;
  for (size_t k = 0; k < n; ++k) *vector_member(instance, HS_STATES, k) = x[k];
  return HS_STATUS_OK;
}

hs_status hs_get_vector(hs_instance* instance, const char* fn, hs_vector which, double values[], size_t n) {
  if (!allowed(instance, fn, which == HS_NOMINALS ? READABLE | HS_INSTANTIATED : READABLE)) return HS_STATUS_ERROR;
  bool indicators = which == HS_INDICATORS;
  size_t expected = indicators ? hs_count_indicators(instance->model) : hs_count_states(instance->model);
  if (check_count(instance, fn, n, expected, indicators ? "event indicators" : "states")) return HS_STATUS_ERROR;
  if (which == HS_NOMINALS) {
    for (size_t k = 0; k < n; ++k) values[k] = 1.0;
    return HS_STATUS_OK;
  }
  if (which == HS_DERIVATIVES ? derivatives(instance) : calculate(instance)) return HS_STATUS_ERROR;
  for (size_t k = 0; k < n; ++k) values[k] = *vector_member(instance, which, k);
  return HS_STATUS_OK;
}

/* The variable `vr` names, checked to be of `type`; NULL after failing.
 * Value reference 0, time, is not in the table. */
static const hs_variable* lookup(hs_instance* instance, const char* fn, hs_type type, uint32_t vr) {
  if (vr == 0 || vr > instance->model->n_variables) {
    if (vr == 0)
      hs_fail(instance, fn, "value reference 0 is time: read it with GetReal/GetFloat64, set it with SetTime");
    else
      hs_fail(instance, fn, "no variable has value reference %u", vr);
    return NULL;
  }
  const hs_variable* v = &instance->model->variables[vr - 1];
  if (v->type != type) {
    hs_fail(instance, fn, "'%s' (value reference %u) is %s, not %s", v->name, vr, type_name(v->type),
            type_name(type));
    return NULL;
  }
  return v;
}

/* Checks a get of `type` and calculates what it reads. */
static hs_status readable(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n) {
  if (!allowed(instance, fn, READABLE)) return HS_STATUS_ERROR;
  bool calculated = false, derivative = false;
  for (size_t i = 0; i < n; ++i) {
    if (vr[i] == 0 && type == HS_REAL) continue;
    const hs_variable* v = lookup(instance, fn, type, vr[i]);
    if (!v) return HS_STATUS_ERROR;
    calculated |= v->kind == HS_OUTPUT || v->kind == HS_LOCAL;
    derivative |= v->derivative > 0;
  }
  if (derivative) return derivatives(instance);
  return calculated ? calculate(instance) : HS_STATUS_OK;
}

static void* member_at(hs_instance* instance, uint32_t vr) {
  return member(instance, &instance->model->variables[vr - 1]);
}

hs_status hs_get(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n,
                 void* values) {
  if (readable(instance, fn, type, vr, n)) return HS_STATUS_ERROR;
  size_t size = value_size(type);
  for (size_t i = 0; i < n; ++i) {
    char* out = (char*)values + i * size;
    if (vr[i] == 0)
      memcpy(out, &instance->time, size);
    else if (type == HS_STRING)
      ((const char**)values)[i] = ((const hs_string*)member_at(instance, vr[i]))->text;
    else
      memcpy(out, member_at(instance, vr[i]), size);
  }
  return HS_STATUS_OK;
}

hs_status hs_get_binary(hs_instance* instance, const char* fn, const uint32_t vr[], size_t n, size_t sizes[],
                        const unsigned char* values[]) {
  if (readable(instance, fn, HS_BINARY, vr, n)) return HS_STATUS_ERROR;
  for (size_t i = 0; i < n; ++i) {
    const hs_binary* b = member_at(instance, vr[i]);
    sizes[i] = b->size;
    values[i] = b->bytes;
  }
  return HS_STATUS_OK;
}

/* The modes a variable may be set in: parameters and exact states until initialization ends, continuous
 * inputs always, discrete inputs not in Continuous-Time Mode, calculated variables never. */
static unsigned settable_in(const hs_variable* v) {
  if (v->kind == HS_PARAMETER || v->exact) return HS_INSTANTIATED | HS_INITIALIZATION;
  if (v->kind != HS_INPUT) return 0;
  unsigned discrete_modes = HS_INSTANTIATED | HS_INITIALIZATION | HS_EVENT_MODE;
  return hs_continuous(v) ? discrete_modes | HS_CONTINUOUS_TIME : discrete_modes;
}

/* Checks a set of `type`: the mode, and that each variable may be set in it. */
static hs_status writable(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n) {
  if (!allowed(instance, fn, HS_INSTANTIATED | HS_INITIALIZATION | HS_EVENT_MODE | HS_CONTINUOUS_TIME))
    return HS_STATUS_ERROR;
  for (size_t i = 0; i < n; ++i) {
    const hs_variable* v = lookup(instance, fn, type, vr[i]);
    if (!v) return HS_STATUS_ERROR;
    if (!(settable_in(v) & instance->mode))
      return hs_fail(instance, fn, "'%s' (value reference %u) cannot be set in %s%s", v->name, vr[i],
                     mode_name(instance->mode),
                     settable_in(v) ? "" : ": the FMU calculates it");
  }
  return HS_STATUS_OK;
}

/* A text or bytes longer than the member holds is refused, naming it. */
static hs_status fits(hs_instance* instance, const char* fn, uint32_t vr, size_t size, size_t capacity) {
  if (size <= capacity) return HS_STATUS_OK;
  return hs_fail(instance, fn, "'%s' takes at most %zu bytes, not %zu", instance->model->variables[vr - 1].name,
                 capacity, size);
}

hs_status hs_set(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n,
                 const void* values) {
  if (writable(instance, fn, type, vr, n)) return HS_STATUS_ERROR;
  if (type == HS_STRING) {
    const char* const* texts = values;
    for (size_t i = 0; i < n; ++i) {
      if (!texts[i]) return hs_fail(instance, fn, "value reference %u: NULL is no string", vr[i]);
      if (fits(instance, fn, vr[i], strlen(texts[i]), sizeof(hs_string) - 1)) return HS_STATUS_ERROR;
    }
    for (size_t i = 0; i < n; ++i) strcpy(((hs_string*)member_at(instance, vr[i]))->text, texts[i]);
    return HS_STATUS_OK;
  }
  size_t size = value_size(type);
  for (size_t i = 0; i < n; ++i) memcpy(member_at(instance, vr[i]), (const char*)values + i * size, size);
  return HS_STATUS_OK;
}

hs_status hs_set_binary(hs_instance* instance, const char* fn, const uint32_t vr[], size_t n, const size_t sizes[],
                        const unsigned char* const values[]) {
  if (writable(instance, fn, HS_BINARY, vr, n)) return HS_STATUS_ERROR;
  for (size_t i = 0; i < n; ++i)
    if (fits(instance, fn, vr[i], sizes[i], sizeof(((hs_binary*)0)->bytes))) return HS_STATUS_ERROR;
  for (size_t i = 0; i < n; ++i) {
    hs_binary* b = member_at(instance, vr[i]);
    b->size = sizes[i];
    if (sizes[i]) memcpy(b->bytes, values[i], sizes[i]);
  }
  return HS_STATUS_OK;
}

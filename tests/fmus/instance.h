/* One model instance behind either FMI version: the model-exchange state
 * machine (which call is allowed in which mode), variable access by value
 * reference with its causality rules, continuous states, derivatives, event
 * indicators and the event update. fmi2_frame.c and fmi3_frame.c are thin
 * adapters over it (types, statuses, memory, the logger).
 *
 * Every function takes the FMI function's name for its messages; a call
 * that is not allowed, or fails, logs why (category logStatusError, always
 * sent), leaves the instance in HS_FAILED and returns HS_STATUS_ERROR. A
 * NULL instance is an error too (with no one to tell). */
#ifndef HILSIM_TEST_FMU_INSTANCE_H
#define HILSIM_TEST_FMU_INSTANCE_H

#include "model.h"

typedef enum {
  HS_INSTANTIATED = 1 << 0,
  HS_INITIALIZATION = 1 << 1,
  HS_EVENT_MODE = 1 << 2,
  HS_CONTINUOUS_TIME = 1 << 3,
  HS_TERMINATED = 1 << 4,
  HS_FAILED = 1 << 5, /* a call returned Error: only get, reset and free */
} hs_mode;

typedef enum { HS_STATUS_OK, HS_STATUS_ERROR } hs_status;

typedef struct hs_instance hs_instance;

/* The frame's side of the logger: one finished message. */
typedef void hs_emit(hs_instance* instance, bool error, const char* category, const char* message);

struct hs_instance {
  const hs_model* model;
  void* data; /* the model's struct, model->size bytes */
  const char* name;
  hs_mode mode;
  const char* fn; /* the FMI function running, for the model's messages */
  double time;
  bool log_events; /* debug logging of category logEvents */
  hs_emit* emit;
  hs_log log; /* what the model reports its failures through */
};

size_t hs_count_states(const hs_model* model);
/* A Real or Float32 not marked discrete: variability continuous (an input
 * settable in Continuous-Time Mode); every other variable is discrete. */
bool hs_continuous(const hs_variable* v);
size_t hs_count_indicators(const hs_model* model);

/* Fills `instance` (the frame allocated it, `data` and `name`) and resets it. */
void hs_init(hs_instance* instance, const hs_model* model, void* data, const char* name, hs_emit* emit,
             bool logging_on);

/* Logs an error naming `fn`, enters HS_FAILED. */
hs_status hs_fail(hs_instance* instance, const char* fn, const char* format, ...)
    __attribute__((format(printf, 3, 4)));
/* For a function of the standard this FMU does not provide. */
hs_status hs_unsupported(hs_instance* instance, const char* fn);
hs_status hs_set_debug_logging(hs_instance* instance, const char* fn, bool on, size_t n,
                               const char* const categories[]);
hs_status hs_reset(hs_instance* instance, const char* fn);
hs_status hs_set_start_time(hs_instance* instance, const char* fn, double start_time);
hs_status hs_enter_initialization(hs_instance* instance, const char* fn);
hs_status hs_exit_initialization(hs_instance* instance, const char* fn);
hs_status hs_enter_event_mode(hs_instance* instance, const char* fn);
hs_status hs_update_discrete_states(hs_instance* instance, const char* fn, hs_event* event);
hs_status hs_enter_continuous_time(hs_instance* instance, const char* fn);
/* *enter_event: the model's step hook asks for a step event. */
hs_status hs_completed_integrator_step(hs_instance* instance, const char* fn, bool* enter_event);
hs_status hs_terminate(hs_instance* instance, const char* fn);

hs_status hs_set_time(hs_instance* instance, const char* fn, double time);
hs_status hs_set_states(hs_instance* instance, const char* fn, const double x[], size_t n);
typedef enum { HS_STATES, HS_NOMINALS, HS_DERIVATIVES, HS_INDICATORS } hs_vector;
/* x, its nominals (all 1), dx/dt or z, n long as the model's. */
hs_status hs_get_vector(hs_instance* instance, const char* fn, hs_vector which, double values[], size_t n);

/* Variables by value reference; `values` is an array of the C type of
 * `type` (double, int32_t, bool, float, int8_t, ...), for HS_STRING of
 * const char* (got: the instance's text, valid until it is set again). */
hs_status hs_get(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n,
                 void* values);
hs_status hs_set(hs_instance* instance, const char* fn, hs_type type, const uint32_t vr[], size_t n,
                 const void* values);
/* Binary variables: each value its size and a pointer to its bytes (got: the instance's). */
hs_status hs_get_binary(hs_instance* instance, const char* fn, const uint32_t vr[], size_t n, size_t sizes[],
                        const unsigned char* values[]);
hs_status hs_set_binary(hs_instance* instance, const char* fn, const uint32_t vr[], size_t n, const size_t sizes[],
                        const unsigned char* const values[]);

#endif

/* Every FMI variable type: an input of each number type and Boolean, each
 * echoed by an output of its type (y_i64 = u_i64 + offset, an Int64
 * parameter, so that an output can leave what a double holds); a String
 * and a Binary parameter and input, each measured by an output (the text's
 * length in bytes, the sum of the bytes). The FMI 2 FMU has those of FMI 2's
 * types (Real, Integer, Boolean, String); no continuous states. */
#include <string.h>

#include "model.h"

typedef struct {
  double u_f64, y_f64;
  float u_f32, y_f32;
  int8_t u_i8, y_i8;
  uint8_t u_u8, y_u8;
  int16_t u_i16, y_i16;
  uint16_t u_u16, y_u16;
  int32_t u_i32, y_i32;
  uint32_t u_u32, y_u32;
  int64_t u_i64, y_i64, offset;
  uint64_t u_u64, y_u64;
  bool u_bool, y_bool;
  hs_string label, text;
  int32_t label_length, text_length;
  hs_binary blob, bytes;
  uint32_t blob_sum, bytes_sum;
} types;

static uint32_t sum(const hs_binary* b) {
  uint32_t s = 0;
  for (size_t i = 0; i < b->size; ++i) s += b->bytes[i];
  return s;
}

static void calculate(void* m, double time) {
  (void)time;
  types* t = m;
  t->y_f64 = t->u_f64, t->y_f32 = t->u_f32;
  t->y_i8 = t->u_i8, t->y_u8 = t->u_u8, t->y_i16 = t->u_i16, t->y_u16 = t->u_u16;
  t->y_i32 = t->u_i32, t->y_u32 = t->u_u32, t->y_i64 = t->u_i64 + t->offset, t->y_u64 = t->u_u64;
  t->y_bool = t->u_bool;
  t->label_length = (int32_t)strlen(t->label.text), t->text_length = (int32_t)strlen(t->text.text);
  t->blob_sum = sum(&t->blob), t->bytes_sum = sum(&t->bytes);
}

/* An input of `type` starting at `start` and the output that echoes it. */
#define ECHO(type_, u, y, start_)                                                                            \
  {.name = #u, .description = "input", .type = type_, .kind = HS_INPUT, .offset = offsetof(types, u),        \
   .start = start_},                                                                                         \
  {.name = #y, .description = "echoes " #u, .type = type_, .kind = HS_OUTPUT, .offset = offsetof(types, y),  \
   .depends = #u}

static const hs_variable variables[] = {
    ECHO(HS_REAL, u_f64, y_f64, 1.5),
    ECHO(HS_FLOAT32, u_f32, y_f32, 0.1),
    ECHO(HS_INT8, u_i8, y_i8, -8),
    ECHO(HS_UINT8, u_u8, y_u8, 200),
    ECHO(HS_INT16, u_i16, y_i16, -300),
    ECHO(HS_UINT16, u_u16, y_u16, 60000),
    ECHO(HS_INTEGER, u_i32, y_i32, -70000),
    ECHO(HS_UINT32, u_u32, y_u32, 4e9),
    ECHO(HS_INT64, u_i64, y_i64, -5e9),
    ECHO(HS_UINT64, u_u64, y_u64, 1e10),
    ECHO(HS_BOOLEAN, u_bool, y_bool, 1),
    {.name = "offset", .description = "added to u_i64", .type = HS_INT64, .kind = HS_PARAMETER,
     .offset = offsetof(types, offset)},
    {.name = "label", .description = "a String parameter", .type = HS_STRING, .kind = HS_PARAMETER,
     .offset = offsetof(types, label), .start_text = "hilsim"},
    {.name = "label_length", .description = "bytes in label", .type = HS_INTEGER, .kind = HS_OUTPUT,
     .offset = offsetof(types, label_length), .depends = ""},
    {.name = "text", .description = "a String input", .type = HS_STRING, .kind = HS_INPUT,
     .offset = offsetof(types, text), .start_text = "abc"},
    {.name = "text_length", .description = "bytes in text", .type = HS_INTEGER, .kind = HS_OUTPUT,
     .offset = offsetof(types, text_length), .depends = "text"},
    {.name = "blob", .description = "a Binary parameter", .type = HS_BINARY, .kind = HS_PARAMETER,
     .offset = offsetof(types, blob), .start_text = "c0ffee"},
    {.name = "blob_sum", .description = "sum of blob's bytes", .type = HS_UINT32, .kind = HS_OUTPUT,
     .offset = offsetof(types, blob_sum), .depends = ""},
    {.name = "bytes", .description = "a Binary input", .type = HS_BINARY, .kind = HS_INPUT,
     .offset = offsetof(types, bytes), .start_text = "0102"},
    {.name = "bytes_sum", .description = "sum of bytes' bytes", .type = HS_UINT32, .kind = HS_OUTPUT,
     .offset = offsetof(types, bytes_sum), .depends = "bytes"},
};

const hs_model hs_this_model = {
    .name = "Types",
    .description = "Every FMI variable type: inputs echoed by outputs, String and Binary measured",
    .token = "{hilsim-test-fmu-Types-1}",
    .stop_time = 1.0,
    .size = sizeof(types),
    .variables = variables,
    .n_variables = sizeof variables / sizeof variables[0],
    .calculate = calculate,
};

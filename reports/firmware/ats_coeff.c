/* ats_coeff.c — C99 reference: parse/validate an ATS coefficient blob and compensate readings.
 * See ats_coeff.h for the contract and docs/coefficients.md for the byte layout (formats 1, 2).
 * Assumes the platform `double` is IEEE-754 binary64 (true for every FPU and soft-float ABI
 * in use); integers are decoded byte by byte, so host endianness does not matter. */
#include "ats_coeff.h"

#include <string.h>

/* Byte offsets of the fixed header (both formats, docs/coefficients.md), then the format-2
 * block; the coefficients follow the header (format 1) or the format-2 block. */
enum {
  OFF_MAGIC = 0,
  OFF_VERSION = 4,
  OFF_N_BIAS = 6,
  OFF_N_SCALE = 7,
  OFF_TOTAL_LEN = 8,
  OFF_RESERVED = 12,
  OFF_SERIAL = 16,
  OFF_MODEL = 48,
  OFF_UNIT = 80,
  OFF_GUID = 88,
  OFF_FIT_ID = 136,
  OFF_CREATED = 144,
  OFF_T_REF = 152,
  OFF_CAL_MIN = 160,
  OFF_CAL_MAX = 168,
  OFF_K1_REF = 176,
  OFF_COEFFS = 184,
  OFF_TAU = 184, /* format 2 */
  OFF_HYST = 192,
  OFF_RATE_COEFF = 200,
  OFF_RATE_WINDOW = 208,
  OFF_DEADBAND = 216,
  OFF_COEFFS_V2 = 224
};

typedef char ats_coeff_header_size_check[(OFF_COEFFS == ATS_COEFF_HEADER_BYTES) ? 1 : -1];
typedef char ats_coeff_v2_size_check[(OFF_COEFFS_V2 - OFF_TAU == ATS_COEFF_V2_BLOCK_BYTES) ? 1 : -1];

const char* ats_coeff_strerror(ats_coeff_status status) {
  switch (status) {
    case ATS_COEFF_OK: return "ok";
    case ATS_COEFF_ERR_NULL_ARG: return "required argument is NULL";
    case ATS_COEFF_ERR_TOO_SHORT: return "blob shorter than the smallest valid blob (196 bytes)";
    case ATS_COEFF_ERR_BAD_MAGIC: return "bad magic: bytes 0..3 are not \"ATSC\"";
    case ATS_COEFF_ERR_UNSUPPORTED_VERSION: return "unsupported format version (expected 1 or 2)";
    case ATS_COEFF_ERR_BAD_ORDER: return "bad orders: n_bias must be 1..8, n_scale 0..8";
    case ATS_COEFF_ERR_TRUNCATED: return "truncated: fewer bytes than the header declares";
    case ATS_COEFF_ERR_TRAILING_BYTES: return "trailing bytes: more bytes than the header declares";
    case ATS_COEFF_ERR_SIZE_FIELD:
      return "total_len does not match 188 (format 2: 228) + 8*(n_bias+n_scale)";
    case ATS_COEFF_ERR_CRC_MISMATCH: return "CRC-32 mismatch: blob corrupted";
    case ATS_COEFF_ERR_RESERVED_NONZERO: return "reserved field is not zero";
    case ATS_COEFF_ERR_BAD_STRING:
      return "text field not NUL-terminated printable ASCII with zero padding (or serial empty)";
    case ATS_COEFF_ERR_BAD_VALUE:
      return "bad value: non-finite number, K1_ref <= 0, cal_min_c >= cal_max_c, creation date "
             "outside 1970..9999, tau < 0, rate window <= 0 or deadband < 0";
    case ATS_COEFF_ERR_SERIAL_MISMATCH: return "blob is for another device serial number";
    case ATS_COEFF_ERR_BAD_INPUT: return "output, temperature or time is not a finite number";
    case ATS_COEFF_ERR_SCALE_NOT_POSITIVE: return "scale factor K1(T) <= 0 at this temperature";
    case ATS_COEFF_ERR_TIME_NOT_INCREASING: return "reading time earlier than the previous reading";
  }
  return "unknown status";
}

const char* ats_coeff_status_name(ats_coeff_status status) {
  switch (status) {
    case ATS_COEFF_OK: return "OK";
    case ATS_COEFF_ERR_NULL_ARG: return "NULL_ARG";
    case ATS_COEFF_ERR_TOO_SHORT: return "TOO_SHORT";
    case ATS_COEFF_ERR_BAD_MAGIC: return "BAD_MAGIC";
    case ATS_COEFF_ERR_UNSUPPORTED_VERSION: return "UNSUPPORTED_VERSION";
    case ATS_COEFF_ERR_BAD_ORDER: return "BAD_ORDER";
    case ATS_COEFF_ERR_TRUNCATED: return "TRUNCATED";
    case ATS_COEFF_ERR_TRAILING_BYTES: return "TRAILING_BYTES";
    case ATS_COEFF_ERR_SIZE_FIELD: return "SIZE_FIELD";
    case ATS_COEFF_ERR_CRC_MISMATCH: return "CRC_MISMATCH";
    case ATS_COEFF_ERR_RESERVED_NONZERO: return "RESERVED_NONZERO";
    case ATS_COEFF_ERR_BAD_STRING: return "BAD_STRING";
    case ATS_COEFF_ERR_BAD_VALUE: return "BAD_VALUE";
    case ATS_COEFF_ERR_SERIAL_MISMATCH: return "SERIAL_MISMATCH";
    case ATS_COEFF_ERR_BAD_INPUT: return "BAD_INPUT";
    case ATS_COEFF_ERR_SCALE_NOT_POSITIVE: return "SCALE_NOT_POSITIVE";
    case ATS_COEFF_ERR_TIME_NOT_INCREASING: return "TIME_NOT_INCREASING";
  }
  return "UNKNOWN";
}

/* Bitwise CRC-32 (no table: 1 KiB of flash saved; a blob is < 400 bytes). */
uint32_t ats_coeff_crc32(const uint8_t* data, size_t len) {
  uint32_t crc = 0xFFFFFFFFu;
  size_t i;
  for (i = 0; i < len; ++i) {
    int bit;
    crc ^= data[i];
    for (bit = 0; bit < 8; ++bit) {
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
  }
  return crc ^ 0xFFFFFFFFu;
}

static uint16_t get_u16(const uint8_t* p) { return (uint16_t)(p[0] | ((unsigned)p[1] << 8)); }

static uint32_t get_u32(const uint8_t* p) {
  return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) | ((uint32_t)p[3] << 24);
}

static uint64_t get_u64(const uint8_t* p) {
  return (uint64_t)get_u32(p) | ((uint64_t)get_u32(p + 4) << 32);
}

static double bits_to_double(uint64_t bits) {
  double d;
  memcpy(&d, &bits, sizeof d);
  return d;
}

/* Finite iff the IEEE-754 exponent field is not all ones (no <math.h> needed). */
static int bits_finite(uint64_t bits) { return ((bits >> 52) & 0x7FFu) != 0x7FFu; }

static int double_finite(double d) {
  uint64_t bits;
  memcpy(&bits, &d, sizeof bits);
  return bits_finite(bits);
}

/* Reads a finite double at p into *out; returns 0 if not finite. */
static int get_finite_f64(const uint8_t* p, double* out) {
  uint64_t bits = get_u64(p);
  *out = bits_to_double(bits);
  return bits_finite(bits);
}

/* Text field of `size` bytes: printable ASCII, NUL-terminated inside the field, zero after.
 * Copies it into dst (size bytes). Returns 0 when malformed or (if require_nonempty) empty. */
static int get_text(const uint8_t* p, size_t size, char* dst, int require_nonempty) {
  size_t i = 0;
  while (i < size && p[i] != 0) {
    if (p[i] < 0x20 || p[i] > 0x7E) return 0;
    ++i;
  }
  if (i == size) return 0; /* no terminating NUL */
  if (require_nonempty && i == 0) return 0;
  for (; i < size; ++i) {
    if (p[i] != 0) return 0;
  }
  memcpy(dst, p, size);
  return 1;
}

static ats_coeff_status parse_into(const uint8_t* b, size_t len, const char* expected_serial,
                                   ats_coeff_set* s) {
  uint32_t total_len;
  size_t expected_len, coeffs;
  unsigned k;
  if (len < ATS_COEFF_MIN_BLOB_BYTES) return ATS_COEFF_ERR_TOO_SHORT;
  if (b[0] != ATS_COEFF_MAGIC_0 || b[1] != ATS_COEFF_MAGIC_1 || b[2] != ATS_COEFF_MAGIC_2 ||
      b[3] != ATS_COEFF_MAGIC_3) {
    return ATS_COEFF_ERR_BAD_MAGIC;
  }
  s->format_version = get_u16(b + OFF_VERSION);
  if (s->format_version != ATS_COEFF_FORMAT_VERSION_1 &&
      s->format_version != ATS_COEFF_FORMAT_VERSION_2) {
    return ATS_COEFF_ERR_UNSUPPORTED_VERSION;
  }
  s->n_bias = b[OFF_N_BIAS];
  s->n_scale = b[OFF_N_SCALE];
  if (s->n_bias < 1u || s->n_bias > ATS_COEFF_MAX_BIAS || s->n_scale > ATS_COEFF_MAX_SCALE) {
    return ATS_COEFF_ERR_BAD_ORDER;
  }
  total_len = get_u32(b + OFF_TOTAL_LEN);
  if (len < total_len) return ATS_COEFF_ERR_TRUNCATED;
  if (len > total_len) return ATS_COEFF_ERR_TRAILING_BYTES;
  expected_len = s->format_version == ATS_COEFF_FORMAT_VERSION_1
                     ? ATS_COEFF_BLOB_BYTES((size_t)s->n_bias, (size_t)s->n_scale)
                     : ATS_COEFF_BLOB_BYTES_V2((size_t)s->n_bias, (size_t)s->n_scale);
  if (total_len != expected_len) return ATS_COEFF_ERR_SIZE_FIELD;
  s->crc32 = get_u32(b + len - ATS_COEFF_CRC_BYTES);
  if (ats_coeff_crc32(b, len - ATS_COEFF_CRC_BYTES) != s->crc32) return ATS_COEFF_ERR_CRC_MISMATCH;
  if (get_u32(b + OFF_RESERVED) != 0u) return ATS_COEFF_ERR_RESERVED_NONZERO;

  if (!get_text(b + OFF_SERIAL, ATS_COEFF_SERIAL_BYTES, s->device_serial, 1) ||
      !get_text(b + OFF_MODEL, ATS_COEFF_MODEL_BYTES, s->model, 0) ||
      !get_text(b + OFF_UNIT, ATS_COEFF_UNIT_BYTES, s->output_unit, 0) ||
      !get_text(b + OFF_GUID, ATS_COEFF_GUID_BYTES, s->fit_guid, 0)) {
    return ATS_COEFF_ERR_BAD_STRING;
  }
  s->fit_id = get_u64(b + OFF_FIT_ID);
  s->created_unix_s = (int64_t)get_u64(b + OFF_CREATED);

  if (!get_finite_f64(b + OFF_T_REF, &s->t_ref_c) ||
      !get_finite_f64(b + OFF_CAL_MIN, &s->cal_min_c) ||
      !get_finite_f64(b + OFF_CAL_MAX, &s->cal_max_c) ||
      !get_finite_f64(b + OFF_K1_REF, &s->k1_ref)) {
    return ATS_COEFF_ERR_BAD_VALUE;
  }
  if (!(s->k1_ref > 0.0) || !(s->cal_min_c < s->cal_max_c)) return ATS_COEFF_ERR_BAD_VALUE;
  if (s->created_unix_s < 0 || s->created_unix_s > ATS_COEFF_MAX_CREATED_UNIX_S) {
    return ATS_COEFF_ERR_BAD_VALUE;
  }
  coeffs = OFF_COEFFS;
  if (s->format_version == ATS_COEFF_FORMAT_VERSION_2) {
    if (!get_finite_f64(b + OFF_TAU, &s->tau_s) || !get_finite_f64(b + OFF_HYST, &s->hysteresis_g) ||
        !get_finite_f64(b + OFF_RATE_COEFF, &s->rate_coeff_g_per_c_per_min) ||
        !get_finite_f64(b + OFF_RATE_WINDOW, &s->rate_window_s) ||
        !get_finite_f64(b + OFF_DEADBAND, &s->rate_deadband_c_per_min)) {
      return ATS_COEFF_ERR_BAD_VALUE;
    }
    if (!(s->tau_s >= 0.0) || !(s->rate_window_s > 0.0) || !(s->rate_deadband_c_per_min >= 0.0)) {
      return ATS_COEFF_ERR_BAD_VALUE;
    }
    coeffs = OFF_COEFFS_V2;
  }
  for (k = 0; k < s->n_bias; ++k) {
    if (!get_finite_f64(b + coeffs + 8u * k, &s->bias_g[k])) return ATS_COEFF_ERR_BAD_VALUE;
  }
  for (k = 0; k < s->n_scale; ++k) {
    if (!get_finite_f64(b + coeffs + 8u * (s->n_bias + k), &s->scale[k])) {
      return ATS_COEFF_ERR_BAD_VALUE;
    }
  }
  if (expected_serial != NULL && strcmp(expected_serial, s->device_serial) != 0) {
    return ATS_COEFF_ERR_SERIAL_MISMATCH;
  }
  return ATS_COEFF_OK;
}

ats_coeff_status ats_coeff_parse(const uint8_t* blob, size_t len, const char* expected_serial,
                                 ats_coeff_set* out) {
  ats_coeff_status status;
  if (out == NULL) return ATS_COEFF_ERR_NULL_ARG;
  memset(out, 0, sizeof *out);
  if (blob == NULL) return ATS_COEFF_ERR_NULL_ARG;
  status = parse_into(blob, len, expected_serial, out);
  if (status != ATS_COEFF_OK) memset(out, 0, sizeof *out);
  return status;
}

/* T clipped to [cal_min_c, cal_max_c] (flags raised), then K0(T) and K1(T) by Horner's rule in
 * dT = T − T_ref:  K0 = b_0 + dT·(b_1 + dT·(b_2 + …)),  K1 = K1_ref · (1 + dT·(s_1 + dT·(s_2 + …))).
 * Returns 0 when K1(T) <= 0. */
static int polynomials(const ats_coeff_set* set, double temp_c, double* k0, double* k1,
                       double* temp_used_c, unsigned* flags) {
  double t = temp_c, dt, s_poly;
  int k;
  if (t < set->cal_min_c) {
    t = set->cal_min_c;
    *flags |= ATS_COMP_FLAG_TEMP_BELOW_RANGE;
  } else if (t > set->cal_max_c) {
    t = set->cal_max_c;
    *flags |= ATS_COMP_FLAG_TEMP_ABOVE_RANGE;
  }
  dt = t - set->t_ref_c;
  *k0 = 0.0;
  for (k = (int)set->n_bias - 1; k >= 0; --k) *k0 = set->bias_g[k] + dt * *k0;
  s_poly = 0.0;
  for (k = (int)set->n_scale - 1; k >= 0; --k) s_poly = dt * (set->scale[k] + s_poly);
  *k1 = set->k1_ref * (1.0 + s_poly);
  *temp_used_c = t;
  return *k1 > 0.0;
}

static int has_dynamic_terms(const ats_coeff_set* set) {
  return set->tau_s > 0.0 || set->hysteresis_g != 0.0 || set->rate_coeff_g_per_c_per_min != 0.0;
}

/* a_i = output / K1(T) − K0(T), T = temp_c clipped to the calibrated range. */
ats_coeff_status ats_coeff_compensate(const ats_coeff_set* set, double output, double temp_c,
                                      ats_comp_result* out) {
  double k0, k1, t;
  unsigned flags = ATS_COMP_FLAG_NONE;
  if (out == NULL) return ATS_COEFF_ERR_NULL_ARG;
  memset(out, 0, sizeof *out);
  if (set == NULL) return ATS_COEFF_ERR_NULL_ARG;
  if (!double_finite(output) || !double_finite(temp_c)) return ATS_COEFF_ERR_BAD_INPUT;
  if (has_dynamic_terms(set)) flags |= ATS_COMP_FLAG_TERMS_IGNORED;
  if (!polynomials(set, temp_c, &k0, &k1, &t, &flags)) return ATS_COEFF_ERR_SCALE_NOT_POSITIVE;
  out->accel_g = output / k1 - k0;
  out->temp_used_c = t;
  out->flags = flags;
  out->model_temp_c = temp_c;
  return ATS_COEFF_OK;
}

void ats_comp_state_init(ats_comp_state* state) {
  if (state != NULL) memset(state, 0, sizeof *state);
}

/* 1 − e^{−x} for x >= 0 without <math.h>: e^{−x} = (e^{−y})^(2^k) with y = x/2^k <= 1/16, where
 * 1 − e^{−y} = y − y²/2! + y³/3! − … (18 terms: the next is below 1e-20 relative), then
 * 1 − e^{−2y} = s·(2 − s) with s = 1 − e^{−y}, k times. Relative error about 1e-16·(k + 1). */
static double one_minus_exp_neg(double x) {
  double y = x, term, sum;
  int k = 0, n;
  if (!(x > 0.0)) return 0.0;
  if (x > 745.0) return 1.0; /* e^{−x} is below the smallest double */
  while (y > 0.0625) {
    y *= 0.5;
    ++k;
  }
  term = y;
  sum = y;
  for (n = 2; n <= 18; ++n) {
    term *= -y / (double)n;
    sum += term;
  }
  while (k-- > 0) sum = sum * (2.0 - sum);
  return sum;
}

/* One reading into the lag state; returns the model temperature T_i (header comment). */
static double lag_step(const ats_coeff_set* set, const ats_comp_state* st, double time_s,
                       double read_c) {
  double h, x, one_minus_alpha;
  if (st->readings == 0u || !(set->tau_s > 0.0)) return read_c;
  h = time_s - st->last_time_s;
  if (!(h > 0.0)) return read_c;
  x = h / set->tau_s;
  one_minus_alpha = one_minus_exp_neg(x);
  return read_c + (st->model_temp_c - st->last_read_c) * (1.0 - one_minus_alpha) -
         (read_c - st->last_read_c) * one_minus_alpha / x;
}

/* Adds (time_s, temp_c) as a checkpoint when due, then the trailing rate, °C/min; *warmup is
 * set when the span is shorter than half the window (rate 0). */
static double rate_step(const ats_coeff_set* set, ats_comp_state* st, double time_s,
                        double temp_c, int* warmup) {
  const double window = set->rate_window_s;
  unsigned k, ref, idx;
  double span;
  *warmup = 1;
  if (!(window > 0.0)) return 0.0;
  if (st->slot_count == 0u ||
      time_s - st->slot_time_s[st->slot_newest] >= window / (double)ATS_COMP_RATE_SLOTS) {
    st->slot_newest = st->slot_count == 0u ? 0u : (st->slot_newest + 1u) % ATS_COMP_RATE_SLOTS;
    st->slot_time_s[st->slot_newest] = time_s;
    st->slot_temp_c[st->slot_newest] = temp_c;
    if (st->slot_count < ATS_COMP_RATE_SLOTS) ++st->slot_count;
  }
  /* newest checkpoint at least one window old, else the oldest held */
  ref = (st->slot_newest + ATS_COMP_RATE_SLOTS - (st->slot_count - 1u)) % ATS_COMP_RATE_SLOTS;
  for (k = 0; k < st->slot_count; ++k) {
    idx = (st->slot_newest + ATS_COMP_RATE_SLOTS - k) % ATS_COMP_RATE_SLOTS;
    if (time_s - st->slot_time_s[idx] >= window) {
      ref = idx;
      break;
    }
  }
  span = time_s - st->slot_time_s[ref];
  if (!(span >= 0.5 * window)) return 0.0;
  *warmup = 0;
  return (temp_c - st->slot_temp_c[ref]) / span * 60.0;
}

/* a_i = (output − K1_ref·(h·branch + c·rate)) / K1(T) − K0(T), T the lagged temperature. */
ats_coeff_status ats_coeff_compensate_step(const ats_coeff_set* set, ats_comp_state* state,
                                           double time_s, double output, double temp_c,
                                           ats_comp_result* out) {
  ats_comp_state next;
  double model_c, rate, k0, k1, t;
  int warmup = 0, branch = 0;
  unsigned flags = ATS_COMP_FLAG_NONE;
  if (out == NULL) return ATS_COEFF_ERR_NULL_ARG;
  memset(out, 0, sizeof *out);
  if (set == NULL || state == NULL) return ATS_COEFF_ERR_NULL_ARG;
  if (!double_finite(time_s) || !double_finite(output) || !double_finite(temp_c)) {
    return ATS_COEFF_ERR_BAD_INPUT;
  }
  if (state->readings > 0u && time_s < state->last_time_s) return ATS_COEFF_ERR_TIME_NOT_INCREASING;

  next = *state;
  model_c = lag_step(set, &next, time_s, temp_c);
  rate = rate_step(set, &next, time_s, model_c, &warmup);
  if (warmup && set->rate_window_s > 0.0) flags |= ATS_COMP_FLAG_RATE_WARMUP;
  if (rate > set->rate_deadband_c_per_min) branch = 1;
  else if (rate < -set->rate_deadband_c_per_min) branch = -1;
  if (!polynomials(set, model_c, &k0, &k1, &t, &flags)) return ATS_COEFF_ERR_SCALE_NOT_POSITIVE;

  next.last_time_s = time_s;
  next.last_read_c = temp_c;
  next.model_temp_c = model_c;
  if (next.readings < 0xFFFFFFFFu) ++next.readings;
  *state = next;

  out->accel_g = (output - set->k1_ref * (set->hysteresis_g * (double)branch +
                                          set->rate_coeff_g_per_c_per_min * rate)) /
                     k1 -
                 k0;
  out->temp_used_c = t;
  out->flags = flags;
  out->model_temp_c = model_c;
  out->rate_c_per_min = rate;
  out->branch = branch;
  return ATS_COEFF_OK;
}

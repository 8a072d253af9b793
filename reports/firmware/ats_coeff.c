/* ats_coeff.c — C99 reference: parse/validate an ATS coefficient blob and compensate readings.
 * See ats_coeff.h for the contract and docs/coefficients.md for the byte layout.
 * Assumes the platform `double` is IEEE-754 binary64 (true for every FPU and soft-float ABI
 * in use); integers are decoded byte by byte, so host endianness does not matter. */
#include "ats_coeff.h"

#include <string.h>

/* Byte offsets of the fixed header (format version 1, docs/coefficients.md). */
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
  OFF_COEFFS = 184
};

typedef char ats_coeff_header_size_check[(OFF_COEFFS == ATS_COEFF_HEADER_BYTES) ? 1 : -1];

const char* ats_coeff_strerror(ats_coeff_status status) {
  switch (status) {
    case ATS_COEFF_OK: return "ok";
    case ATS_COEFF_ERR_NULL_ARG: return "required argument is NULL";
    case ATS_COEFF_ERR_TOO_SHORT: return "blob shorter than the smallest valid blob (196 bytes)";
    case ATS_COEFF_ERR_BAD_MAGIC: return "bad magic: bytes 0..3 are not \"ATSC\"";
    case ATS_COEFF_ERR_UNSUPPORTED_VERSION: return "unsupported format version (expected 1)";
    case ATS_COEFF_ERR_BAD_ORDER: return "bad orders: n_bias must be 1..8, n_scale 0..8";
    case ATS_COEFF_ERR_TRUNCATED: return "truncated: fewer bytes than the header declares";
    case ATS_COEFF_ERR_TRAILING_BYTES: return "trailing bytes: more bytes than the header declares";
    case ATS_COEFF_ERR_SIZE_FIELD: return "total_len does not match 188 + 8*(n_bias+n_scale)";
    case ATS_COEFF_ERR_CRC_MISMATCH: return "CRC-32 mismatch: blob corrupted";
    case ATS_COEFF_ERR_RESERVED_NONZERO: return "reserved field is not zero";
    case ATS_COEFF_ERR_BAD_STRING:
      return "text field not NUL-terminated printable ASCII with zero padding (or serial empty)";
    case ATS_COEFF_ERR_BAD_VALUE:
      return "bad value: non-finite number, K1_ref <= 0, cal_min_c >= cal_max_c or creation date "
             "outside 1970..9999";
    case ATS_COEFF_ERR_SERIAL_MISMATCH: return "blob is for another device serial number";
    case ATS_COEFF_ERR_BAD_INPUT: return "output or temperature is not a finite number";
    case ATS_COEFF_ERR_SCALE_NOT_POSITIVE: return "scale factor K1(T) <= 0 at this temperature";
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
  size_t expected_len;
  unsigned k;
  if (len < ATS_COEFF_MIN_BLOB_BYTES) return ATS_COEFF_ERR_TOO_SHORT;
  if (b[0] != ATS_COEFF_MAGIC_0 || b[1] != ATS_COEFF_MAGIC_1 || b[2] != ATS_COEFF_MAGIC_2 ||
      b[3] != ATS_COEFF_MAGIC_3) {
    return ATS_COEFF_ERR_BAD_MAGIC;
  }
  s->format_version = get_u16(b + OFF_VERSION);
  if (s->format_version != ATS_COEFF_FORMAT_VERSION) return ATS_COEFF_ERR_UNSUPPORTED_VERSION;
  s->n_bias = b[OFF_N_BIAS];
  s->n_scale = b[OFF_N_SCALE];
  if (s->n_bias < 1u || s->n_bias > ATS_COEFF_MAX_BIAS || s->n_scale > ATS_COEFF_MAX_SCALE) {
    return ATS_COEFF_ERR_BAD_ORDER;
  }
  total_len = get_u32(b + OFF_TOTAL_LEN);
  if (len < total_len) return ATS_COEFF_ERR_TRUNCATED;
  if (len > total_len) return ATS_COEFF_ERR_TRAILING_BYTES;
  expected_len = ATS_COEFF_BLOB_BYTES((size_t)s->n_bias, (size_t)s->n_scale);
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
  for (k = 0; k < s->n_bias; ++k) {
    if (!get_finite_f64(b + OFF_COEFFS + 8u * k, &s->bias_g[k])) return ATS_COEFF_ERR_BAD_VALUE;
  }
  for (k = 0; k < s->n_scale; ++k) {
    if (!get_finite_f64(b + OFF_COEFFS + 8u * (s->n_bias + k), &s->scale[k])) {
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

/* a_i = output / K1(T) − K0(T), T clipped to [cal_min_c, cal_max_c]; Horner in dT = T − T_ref:
 *   K0 = b_0 + dT·(b_1 + dT·(b_2 + …)),   K1 = K1_ref · (1 + dT·(s_1 + dT·(s_2 + …))) */
ats_coeff_status ats_coeff_compensate(const ats_coeff_set* set, double output, double temp_c,
                                      ats_comp_result* out) {
  double t, dt, k0, s_poly, k1;
  unsigned flags = ATS_COMP_FLAG_NONE;
  int k;
  if (out == NULL) return ATS_COEFF_ERR_NULL_ARG;
  memset(out, 0, sizeof *out);
  if (set == NULL) return ATS_COEFF_ERR_NULL_ARG;
  if (!double_finite(output) || !double_finite(temp_c)) return ATS_COEFF_ERR_BAD_INPUT;

  t = temp_c;
  if (t < set->cal_min_c) {
    t = set->cal_min_c;
    flags |= ATS_COMP_FLAG_TEMP_BELOW_RANGE;
  } else if (t > set->cal_max_c) {
    t = set->cal_max_c;
    flags |= ATS_COMP_FLAG_TEMP_ABOVE_RANGE;
  }
  dt = t - set->t_ref_c;

  k0 = 0.0;
  for (k = (int)set->n_bias - 1; k >= 0; --k) k0 = set->bias_g[k] + dt * k0;
  s_poly = 0.0;
  for (k = (int)set->n_scale - 1; k >= 0; --k) s_poly = dt * (set->scale[k] + s_poly);
  k1 = set->k1_ref * (1.0 + s_poly);
  if (!(k1 > 0.0)) return ATS_COEFF_ERR_SCALE_NOT_POSITIVE;

  out->accel_g = output / k1 - k0;
  out->temp_used_c = t;
  out->flags = flags;
  return ATS_COEFF_OK;
}

/* ats_coeff.h — ATS coefficient blob: parse, validate, compensate (C99 reference).
 *
 * Dependency-free (only <stddef.h>, <stdint.h>); no heap, no globals, reentrant.
 * Firmware engineers may take ats_coeff.h + ats_coeff.c as they are. Compiles with
 *   cc -std=c99 -Wall -Wextra -pedantic -Werror -c ats_coeff.c
 * The blob layout is documented byte by byte in docs/coefficients.md (format version 1,
 * all fields little-endian, coefficients IEEE-754 binary64).
 *
 * Model (DOMAIN.md notation), compensation of one reading:
 *
 *     a_i = output / K1(T) − K0(T)                                  g
 *     K0(T) = Σ_{k=0..n} b_k · (T − T_ref)^k                        g, b_k in g/°C^k
 *     K1(T) = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)          output unit per g
 *
 * with T clipped to the calibrated range [cal_min_c, cal_max_c] and a flag raised when
 * clipping happened (the polynomials are not trusted outside the range they were fitted on).
 */
#ifndef ATS_COEFF_H
#define ATS_COEFF_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- format constants ------------------------------------------------------------- */
#define ATS_COEFF_MAGIC_0 'A'
#define ATS_COEFF_MAGIC_1 'T'
#define ATS_COEFF_MAGIC_2 'S'
#define ATS_COEFF_MAGIC_3 'C'
#define ATS_COEFF_FORMAT_VERSION 1u

#define ATS_COEFF_SERIAL_BYTES 32u /* NUL-padded ASCII, at most 31 characters */
#define ATS_COEFF_MODEL_BYTES 32u  /* NUL-padded ASCII, at most 31 characters */
#define ATS_COEFF_UNIT_BYTES 8u    /* NUL-padded ASCII, at most 7 characters, e.g. "mA" */
#define ATS_COEFF_GUID_BYTES 48u   /* NUL-padded ASCII, at most 47 characters */

#define ATS_COEFF_MAX_BIAS 8u  /* b_0..b_7: bias polynomial of order ≤ 7 */
#define ATS_COEFF_MAX_SCALE 8u /* s_1..s_8: scale-factor polynomial of order ≤ 8 */

/* created_unix_s in 0..ATS_COEFF_MAX_CREATED_UNIX_S: 1970-01-01T00:00:00Z .. 9999-12-31T23:59:59Z */
#define ATS_COEFF_MAX_CREATED_UNIX_S INT64_C(253402300799)

#define ATS_COEFF_HEADER_BYTES 184u /* fixed part, before the coefficients */
#define ATS_COEFF_CRC_BYTES 4u
/* Blob size for n_bias b_k and n_scale s_k coefficients. */
#define ATS_COEFF_BLOB_BYTES(n_bias, n_scale) \
  (ATS_COEFF_HEADER_BYTES + 8u * ((n_bias) + (n_scale)) + ATS_COEFF_CRC_BYTES)
#define ATS_COEFF_MIN_BLOB_BYTES ATS_COEFF_BLOB_BYTES(1u, 0u)
#define ATS_COEFF_MAX_BLOB_BYTES ATS_COEFF_BLOB_BYTES(ATS_COEFF_MAX_BIAS, ATS_COEFF_MAX_SCALE)

/* ---- result codes -------------------------------------------------------------------- */
typedef enum ats_coeff_status {
  ATS_COEFF_OK = 0,
  ATS_COEFF_ERR_NULL_ARG = 1,            /* a required pointer argument was NULL */
  ATS_COEFF_ERR_TOO_SHORT = 2,           /* fewer bytes than the smallest valid blob */
  ATS_COEFF_ERR_BAD_MAGIC = 3,           /* bytes 0..3 are not "ATSC": not a coefficient blob */
  ATS_COEFF_ERR_UNSUPPORTED_VERSION = 4, /* format version is not ATS_COEFF_FORMAT_VERSION */
  ATS_COEFF_ERR_BAD_ORDER = 5,           /* n_bias not in 1..8 or n_scale not in 0..8 */
  ATS_COEFF_ERR_TRUNCATED = 6,           /* fewer bytes than the size the header declares */
  ATS_COEFF_ERR_TRAILING_BYTES = 7,      /* more bytes than the size the header declares */
  ATS_COEFF_ERR_SIZE_FIELD = 8,          /* total_len disagrees with the orders */
  ATS_COEFF_ERR_CRC_MISMATCH = 9,        /* stored CRC-32 differs from the computed one */
  ATS_COEFF_ERR_RESERVED_NONZERO = 10,   /* a reserved field is not zero */
  ATS_COEFF_ERR_BAD_STRING = 11,         /* text field unterminated, non-ASCII or not zero-padded */
  ATS_COEFF_ERR_BAD_VALUE = 12,          /* non-finite number, K1_ref <= 0, cal_min >= cal_max, or
                                            created_unix_s outside 0..ATS_COEFF_MAX_CREATED_UNIX_S */
  ATS_COEFF_ERR_SERIAL_MISMATCH = 13,    /* blob is for another device serial number */
  ATS_COEFF_ERR_BAD_INPUT = 14,          /* compensate(): output or temperature not finite */
  ATS_COEFF_ERR_SCALE_NOT_POSITIVE = 15  /* compensate(): K1(T) <= 0 at the clipped temperature */
} ats_coeff_status;

/* Short English text for a status, never NULL (e.g. "CRC-32 mismatch"). */
const char* ats_coeff_strerror(ats_coeff_status status);
/* Stable upper-case identifier for a status, never NULL (e.g. "CRC_MISMATCH"). */
const char* ats_coeff_status_name(ats_coeff_status status);

/* ---- decoded coefficient set ----------------------------------------------------------- */
typedef struct ats_coeff_set {
  uint16_t format_version;
  uint8_t n_bias;  /* number of b_k, k = 0..n_bias-1 */
  uint8_t n_scale; /* number of s_k, k = 1..n_scale */
  char device_serial[ATS_COEFF_SERIAL_BYTES]; /* NUL-terminated */
  char model[ATS_COEFF_MODEL_BYTES];          /* NUL-terminated */
  char output_unit[ATS_COEFF_UNIT_BYTES];     /* NUL-terminated, e.g. "mA" */
  char fit_guid[ATS_COEFF_GUID_BYTES];        /* NUL-terminated */
  uint64_t fit_id;
  int64_t created_unix_s; /* seconds since 1970-01-01T00:00:00Z */
  double t_ref_c;
  double cal_min_c;
  double cal_max_c;
  double k1_ref;                        /* output unit per g */
  double bias_g[ATS_COEFF_MAX_BIAS];    /* b_k, g/°C^k; entries >= n_bias are 0 */
  double scale[ATS_COEFF_MAX_SCALE];    /* scale[k-1] = s_k, 1/°C^k; entries >= n_scale are 0 */
  uint32_t crc32;                       /* CRC-32 stored in (and verified against) the blob */
} ats_coeff_set;

/* CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF)
 * of `len` bytes. ats_coeff_crc32("123456789", 9) == 0xCBF43926. data may be NULL if len == 0. */
uint32_t ats_coeff_crc32(const uint8_t* data, size_t len);

/* Parse and validate a blob of `len` bytes into *out.
 * Checks, in this order: size >= ATS_COEFF_MIN_BLOB_BYTES, magic, format version, orders,
 * declared size against `len` (TRUNCATED / TRAILING_BYTES) and against the orders, CRC-32,
 * reserved field, text fields, numeric values, and finally — if expected_serial is not NULL —
 * that the device serial equals expected_serial exactly.
 * Returns ATS_COEFF_OK and fills *out; on any error *out is left zeroed and the first failed
 * check is returned. Never reads outside blob[0..len). */
ats_coeff_status ats_coeff_parse(const uint8_t* blob, size_t len, const char* expected_serial,
                                 ats_coeff_set* out);

/* ---- compensation -------------------------------------------------------------------- */
#define ATS_COMP_FLAG_NONE 0u
#define ATS_COMP_FLAG_TEMP_BELOW_RANGE 1u /* T < cal_min_c, clipped to cal_min_c */
#define ATS_COMP_FLAG_TEMP_ABOVE_RANGE 2u /* T > cal_max_c, clipped to cal_max_c */

typedef struct ats_comp_result {
  double accel_g;     /* compensated input-axis acceleration a_i, g */
  double temp_used_c; /* temperature the polynomials were evaluated at (after clipping), °C */
  unsigned flags;     /* ATS_COMP_FLAG_* */
} ats_comp_result;

/* Compensate one raw reading `output` (in set->output_unit, e.g. mA) taken at sensing-element
 * temperature `temp_c` (°C) into g, with the model above. Temperature outside the calibrated
 * range is clipped and flagged (the result is still computed). Errors: NULL_ARG, BAD_INPUT
 * (output or temp_c NaN/infinite), SCALE_NOT_POSITIVE (K1(T) <= 0); on error *out is zeroed. */
ats_coeff_status ats_coeff_compensate(const ats_coeff_set* set, double output, double temp_c,
                                      ats_comp_result* out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ATS_COEFF_H */

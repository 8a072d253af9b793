/* ats_coeff.h — ATS coefficient blob: parse, validate, compensate (C99 reference).
 *
 * Dependency-free (only <stddef.h>, <stdint.h>); no heap, no globals, reentrant.
 * Firmware engineers may take ats_coeff.h + ats_coeff.c as they are. Compiles with
 *   cc -std=c99 -Wall -Wextra -pedantic -Werror -c ats_coeff.c
 * The blob layout is documented byte by byte in docs/coefficients.md (format versions 1 and
 * 2, all fields little-endian, coefficients IEEE-754 binary64). This reader reads both.
 *
 * Model (DOMAIN.md notation), compensation of one reading:
 *
 *     a_i = (output − K1_ref·(h·branch + c·rate)) / K1(T) − K0(T)       g
 *     K0(T) = Σ_{k=0..n} b_k · (T − T_ref)^k                            g, b_k in g/°C^k
 *     K1(T) = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)              output unit per g
 *
 * with T clipped to the calibrated range [cal_min_c, cal_max_c] and a flag raised when
 * clipping happened (the polynomials are not trusted outside the range they were fitted on).
 * Format 1 carries K0 and K1 only (h = c = 0, T = the temperature read). Format 2 adds what
 * firmware needs to apply the lag and the hysteresis the fit found, from its own readings:
 *
 *     T      = model (sensing-element) temperature: the temperature read passed through the
 *              one-pole lag dT/dt = (T_read − T)/τ (τ = 0: T = T_read), exact for T_read
 *              linear between readings; T = T_read at the first reading (equilibrium);
 *     rate   = trailing rate of T over about rate_window_s, °C/min (see ats_comp_state);
 *     branch = +1 when rate > rate_deadband_c_per_min (heating), −1 when rate <
 *              −rate_deadband_c_per_min (cooling), 0 otherwise (soak, or rate not yet known).
 * Those need a time series: ats_coeff_compensate_step() with an ats_comp_state per unit.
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
#define ATS_COEFF_FORMAT_VERSION_1 1u /* K0, K1 */
#define ATS_COEFF_FORMAT_VERSION_2 2u /* + lag τ, hysteresis h, rate term c, rate estimate */
#define ATS_COEFF_FORMAT_VERSION ATS_COEFF_FORMAT_VERSION_2 /* newest this reader reads */

#define ATS_COEFF_SERIAL_BYTES 32u /* NUL-padded ASCII, at most 31 characters */
#define ATS_COEFF_MODEL_BYTES 32u  /* NUL-padded ASCII, at most 31 characters */
#define ATS_COEFF_UNIT_BYTES 8u    /* NUL-padded ASCII, at most 7 characters, e.g. "mA" */
#define ATS_COEFF_GUID_BYTES 48u   /* NUL-padded ASCII, at most 47 characters */

#define ATS_COEFF_MAX_BIAS 8u  /* b_0..b_7: bias polynomial of order ≤ 7 */
#define ATS_COEFF_MAX_SCALE 8u /* s_1..s_8: scale-factor polynomial of order ≤ 8 */

/* created_unix_s in 0..ATS_COEFF_MAX_CREATED_UNIX_S: 1970-01-01T00:00:00Z .. 9999-12-31T23:59:59Z */
#define ATS_COEFF_MAX_CREATED_UNIX_S INT64_C(253402300799)

#define ATS_COEFF_HEADER_BYTES 184u   /* fixed part shared by both formats */
#define ATS_COEFF_V2_BLOCK_BYTES 40u  /* format 2: τ, h, c, rate window, deadband (5 × f64) */
#define ATS_COEFF_CRC_BYTES 4u
/* Blob size for n_bias b_k and n_scale s_k coefficients, format 1 and format 2. */
#define ATS_COEFF_BLOB_BYTES(n_bias, n_scale) \
  (ATS_COEFF_HEADER_BYTES + 8u * ((n_bias) + (n_scale)) + ATS_COEFF_CRC_BYTES)
#define ATS_COEFF_BLOB_BYTES_V2(n_bias, n_scale) \
  (ATS_COEFF_BLOB_BYTES(n_bias, n_scale) + ATS_COEFF_V2_BLOCK_BYTES)
#define ATS_COEFF_MIN_BLOB_BYTES ATS_COEFF_BLOB_BYTES(1u, 0u) /* 196: smallest format-1 blob */
#define ATS_COEFF_MAX_BLOB_BYTES ATS_COEFF_BLOB_BYTES_V2(ATS_COEFF_MAX_BIAS, ATS_COEFF_MAX_SCALE)

/* ---- result codes -------------------------------------------------------------------- */
typedef enum ats_coeff_status {
  ATS_COEFF_OK = 0,
  ATS_COEFF_ERR_NULL_ARG = 1,            /* a required pointer argument was NULL */
  ATS_COEFF_ERR_TOO_SHORT = 2,           /* fewer bytes than the smallest valid blob */
  ATS_COEFF_ERR_BAD_MAGIC = 3,           /* bytes 0..3 are not "ATSC": not a coefficient blob */
  ATS_COEFF_ERR_UNSUPPORTED_VERSION = 4, /* format version is neither 1 nor 2 */
  ATS_COEFF_ERR_BAD_ORDER = 5,           /* n_bias not in 1..8 or n_scale not in 0..8 */
  ATS_COEFF_ERR_TRUNCATED = 6,           /* fewer bytes than the size the header declares */
  ATS_COEFF_ERR_TRAILING_BYTES = 7,      /* more bytes than the size the header declares */
  ATS_COEFF_ERR_SIZE_FIELD = 8,          /* total_len disagrees with the version and orders */
  ATS_COEFF_ERR_CRC_MISMATCH = 9,        /* stored CRC-32 differs from the computed one */
  ATS_COEFF_ERR_RESERVED_NONZERO = 10,   /* a reserved field is not zero */
  ATS_COEFF_ERR_BAD_STRING = 11,         /* text field unterminated, non-ASCII or not zero-padded */
  ATS_COEFF_ERR_BAD_VALUE = 12,          /* non-finite number, K1_ref <= 0, cal_min >= cal_max,
                                          * created_unix_s outside 0..ATS_COEFF_MAX_CREATED_UNIX_S,
                                          * τ < 0, rate window <= 0 or deadband < 0 */
  ATS_COEFF_ERR_SERIAL_MISMATCH = 13,    /* blob is for another device serial number */
  ATS_COEFF_ERR_BAD_INPUT = 14,          /* compensate: output, temperature or time not finite */
  ATS_COEFF_ERR_SCALE_NOT_POSITIVE = 15, /* compensate: K1(T) <= 0 at the clipped temperature */
  ATS_COEFF_ERR_TIME_NOT_INCREASING = 16 /* compensate_step: time earlier than the last reading */
} ats_coeff_status;

/* Short English text for a status, never NULL (e.g. "CRC-32 mismatch"). */
const char* ats_coeff_strerror(ats_coeff_status status);
/* Stable upper-case identifier for a status, never NULL (e.g. "CRC_MISMATCH"). */
const char* ats_coeff_status_name(ats_coeff_status status);

/* ---- decoded coefficient set ----------------------------------------------------------- */
typedef struct ats_coeff_set {
  uint16_t format_version; /* 1 or 2 */
  uint8_t n_bias;  /* number of b_k, k = 0..n_bias-1 */
  uint8_t n_scale; /* number of s_k, k = 1..n_scale */
  char device_serial[ATS_COEFF_SERIAL_BYTES]; /* NUL-terminated */
  char model[ATS_COEFF_MODEL_BYTES];          /* NUL-terminated */
  char output_unit[ATS_COEFF_UNIT_BYTES];     /* NUL-terminated, e.g. "mA" */
  char fit_guid[ATS_COEFF_GUID_BYTES];        /* NUL-terminated */
  uint64_t fit_id;
  int64_t created_unix_s; /* when the fit was made, seconds since 1970-01-01T00:00:00Z */
  double t_ref_c;
  double cal_min_c;
  double cal_max_c;
  double k1_ref;                        /* output unit per g */
  double bias_g[ATS_COEFF_MAX_BIAS];    /* b_k, g/°C^k; entries >= n_bias are 0 */
  double scale[ATS_COEFF_MAX_SCALE];    /* scale[k-1] = s_k, 1/°C^k; entries >= n_scale are 0 */
  /* Format 2 only (all 0 for a format-1 blob): */
  double tau_s;                      /* lag τ of the element behind the temperature read, s; 0 = none */
  double hysteresis_g;               /* h, g (input-referred); 0 = none */
  double rate_coeff_g_per_c_per_min; /* c, g per °C/min; 0 = none */
  double rate_window_s;              /* trailing window of the rate estimate, s (> 0 in format 2) */
  double rate_deadband_c_per_min;    /* |rate| <= this counts as a soak (branch 0), °C/min */
  uint32_t crc32;                    /* CRC-32 stored in (and verified against) the blob */
} ats_coeff_set;

/* CRC-32 (IEEE 802.3 / zlib: reflected polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF)
 * of `len` bytes. ats_coeff_crc32("123456789", 9) == 0xCBF43926. data may be NULL if len == 0. */
uint32_t ats_coeff_crc32(const uint8_t* data, size_t len);

/* Parse and validate a blob of `len` bytes (format 1 or 2) into *out.
 * Checks, in this order: size >= ATS_COEFF_MIN_BLOB_BYTES, magic, format version, orders,
 * declared size against `len` (TRUNCATED / TRAILING_BYTES) and against version and orders,
 * CRC-32, reserved field, text fields, numeric values, and finally — if expected_serial is not
 * NULL — that the device serial equals expected_serial exactly.
 * Returns ATS_COEFF_OK and fills *out; on any error *out is left zeroed and the first failed
 * check is returned. Never reads outside blob[0..len). */
ats_coeff_status ats_coeff_parse(const uint8_t* blob, size_t len, const char* expected_serial,
                                 ats_coeff_set* out);

/* ---- compensation -------------------------------------------------------------------- */
#define ATS_COMP_FLAG_NONE 0u
#define ATS_COMP_FLAG_TEMP_BELOW_RANGE 1u /* T < cal_min_c, clipped to cal_min_c */
#define ATS_COMP_FLAG_TEMP_ABOVE_RANGE 2u /* T > cal_max_c, clipped to cal_max_c */
#define ATS_COMP_FLAG_TERMS_IGNORED 4u    /* stateless call on a set with τ, h or c: K0, K1 only */
#define ATS_COMP_FLAG_RATE_WARMUP 8u      /* less than half a rate window since the state was
                                           * initialised: rate 0, branch 0 */

typedef struct ats_comp_result {
  double accel_g;        /* compensated input-axis acceleration a_i, g */
  double temp_used_c;    /* temperature the polynomials were evaluated at (after clipping), °C */
  unsigned flags;        /* ATS_COMP_FLAG_* */
  double model_temp_c;   /* model temperature T before clipping, °C (= temp_c without lag) */
  double rate_c_per_min; /* trailing rate of T, °C/min (0 for the stateless call) */
  int branch;            /* +1 heating, −1 cooling, 0 soak / unknown */
} ats_comp_result;

/* Stateless compensation of one raw reading `output` (in set->output_unit, e.g. mA) taken at
 * sensing-element temperature `temp_c` (°C): a_i = output / K1(T) − K0(T), T = temp_c clipped
 * to the calibrated range and flagged (the result is still computed). τ, h and c of a format-2
 * set are NOT applied (they need a time series): ATS_COMP_FLAG_TERMS_IGNORED says so.
 * Errors: NULL_ARG, BAD_INPUT (output or temp_c NaN/infinite), SCALE_NOT_POSITIVE
 * (K1(T) <= 0); on error *out is zeroed. */
ats_coeff_status ats_coeff_compensate(const ats_coeff_set* set, double output, double temp_c,
                                      ats_comp_result* out);

/* ---- compensation of a time series (format 2: lag and hysteresis) --------------------- */
#define ATS_COMP_RATE_SLOTS 8u /* checkpoints of the trailing rate estimate */

/* What compensating a time series remembers between readings (about 180 bytes). One per unit;
 * initialise with ats_comp_state_init() at power-on and after loading new coefficients.
 *
 * Lag (τ > 0), exact step for the temperature read, c, linear between readings at t_{i−1}
 * and t_i (h = t_i − t_{i−1} > 0, α = e^{−h/τ}):
 *     T_i = c_i + (T_{i−1} − c_{i−1})·α − (c_i − c_{i−1})·(τ/h)·(1 − α)
 * and T_i = c_i when h = 0 (as the station's fit does).
 * Rate: checkpoints (t, T) are kept every rate_window_s / ATS_COMP_RATE_SLOTS seconds or more
 * (a reading becomes a checkpoint when that long has passed since the newest one); the
 * reference is the newest checkpoint at least rate_window_s old, else the oldest held; with
 * span = t − t_ref: rate = (T − T_ref)/span · 60 when span >= rate_window_s / 2, else 0
 * (ATS_COMP_FLAG_RATE_WARMUP). Fields are private to ats_coeff.c. */
typedef struct ats_comp_state {
  uint32_t readings;    /* readings since init (saturates at UINT32_MAX) */
  double last_time_s;   /* time of the previous reading, s */
  double last_read_c;   /* temperature read at the previous reading, °C */
  double model_temp_c;  /* T at the previous reading, °C */
  double slot_time_s[ATS_COMP_RATE_SLOTS];
  double slot_temp_c[ATS_COMP_RATE_SLOTS];
  unsigned slot_count;  /* checkpoints held, 0..ATS_COMP_RATE_SLOTS */
  unsigned slot_newest; /* index of the newest checkpoint */
} ats_comp_state;

/* Reset *state to "no reading yet". NULL is ignored. */
void ats_comp_state_init(ats_comp_state* state);

/* Compensate reading `output` taken at `time_s` (any monotonic clock, s) with the unit's own
 * temperature reading `temp_c` (°C), applying everything the set carries: the lag τ, the
 * branch offset h and the rate term c (a format-1 set gives what ats_coeff_compensate gives).
 * Advances *state. Errors: NULL_ARG, BAD_INPUT (a non-finite argument), TIME_NOT_INCREASING
 * (time_s < the previous reading's), SCALE_NOT_POSITIVE; on error *out is zeroed and *state
 * is left unchanged. */
ats_coeff_status ats_coeff_compensate_step(const ats_coeff_set* set, ats_comp_state* state,
                                           double time_s, double output, double temp_c,
                                           ats_comp_result* out);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* ATS_COEFF_H */

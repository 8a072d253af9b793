// coefficient_set.hpp — the temperature-compensation coefficients of one accelerometer,
// as exported to firmware, and the compensation firmware applies with them.
//
// Model (DOMAIN.md notation):
//
//     output = K1(T) · (K0(T) + a_i) + K1_ref · (h·branch + c·rate)   (K2, δ ignored)
//     K0(T)  = Σ_{k=0..n} b_k · (T − T_ref)^k                        g, b_k in g/°C^k
//     K1(T)  = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)          output unit per g
//
// Compensation (what firmware runs):  a_i = (output − K1_ref·(h·branch + c·rate)) / K1(T) − K0(T),
// with T clipped to [cal_min_c, cal_max_c] and a flag raised when it was clipped. Format 1
// carries K0 and K1 only (h = c = 0, T = the temperature read); format 2 also carries the lag τ
// (T = the temperature read through dT/dt = (T_read − T)/τ), h, c and the trailing rate
// estimate (window, deadband) that gives `rate` and `branch` — the equations are those of the
// C99 reference, reports/firmware/ats_coeff.h, which FirmwareCompensator re-implements.
//
// CoefficientSet is self-contained (no dependency on fit/ or db/): whoever converts a
// FitResult fills these fields. The limits below are those of blob formats 1 and 2.
#pragma once

#include "ats/reports/error.hpp"

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace ats::reports {

inline constexpr std::size_t kMaxBiasCoeffs = 8;    ///< b_0..b_7
inline constexpr std::size_t kMaxScaleCoeffs = 8;   ///< s_1..s_8
inline constexpr std::size_t kMaxSerialChars = 31;
inline constexpr std::size_t kMaxModelChars = 31;
inline constexpr std::size_t kMaxUnitChars = 7;
inline constexpr std::size_t kMaxFitGuidChars = 47;
/// created_unix_s in [0, kMaxCreatedUnixS]: 1970-01-01T00:00:00Z .. 9999-12-31T23:59:59Z,
/// the dates YYYY-MM-DD prints (a larger count is a corrupted or made-up field).
inline constexpr std::int64_t kMaxCreatedUnixS = 253402300799;
inline constexpr std::uint16_t kFormatV1 = 1;  ///< K0, K1
inline constexpr std::uint16_t kFormatV2 = 2;  ///< + τ, h, c and the rate estimate
/// Checkpoints of the trailing rate estimate (ATS_COMP_RATE_SLOTS of the C reference).
inline constexpr std::size_t kRateSlots = 8;

struct CoefficientSet {
  std::uint16_t format_version = kFormatV1;  ///< 1 or 2: which blob this set is
  std::string device_serial;       ///< 1..31 printable ASCII characters
  std::string model;               ///< 0..31 printable ASCII characters
  std::string output_unit = "mA";  ///< unit of the raw output, 0..7 characters
  double t_ref_c = 20.0;           ///< T_ref, °C
  double cal_min_c = 0.0;          ///< lowest calibrated temperature, °C
  double cal_max_c = 0.0;          ///< highest calibrated temperature, °C (> cal_min_c)
  std::vector<double> bias_g;      ///< b_k for k = 0..n (bias_g[k]), g/°C^k; 1..8 entries
  double k1_ref = 0.0;             ///< K1 at T_ref, output unit per g (> 0)
  std::vector<double> scale;       ///< s_k for k = 1..m (scale[k-1]), 1/°C^k; 0..8 entries
  std::uint64_t fit_id = 0;        ///< database id of the fit these came from (0: none)
  std::string fit_guid;            ///< GUID or hash of that fit, 0..47 printable ASCII
  std::int64_t created_unix_s = 0; ///< when the set was made, seconds since 1970-01-01Z, 0..kMaxCreatedUnixS
  // Format 2 only (0 in format 1):
  double tau_s = 0.0;                       ///< lag of the element behind the temperature read, s (0: none)
  double hysteresis_g = 0.0;                ///< h, g, ±h on the heating / cooling branch
  double rate_coeff_g_per_c_per_min = 0.0;  ///< c, g per °C/min
  double rate_window_s = 0.0;               ///< trailing window of the rate estimate, s (> 0 in format 2)
  double rate_deadband_c_per_min = 0.0;     ///< |rate| ≤ this is a soak (branch 0), °C/min

  bool operator==(const CoefficientSet&) const = default;
};

/// Checks every field against the limits above (and that all numbers are finite,
/// k1_ref > 0, cal_min_c < cal_max_c, created_unix_s a date in years 1970..9999; format 2: τ ≥ 0,
/// rate_window_s > 0, deadband ≥ 0; format 1: τ, h, c, window and deadband all 0). Returns nullopt
/// when valid, else the first problem with the field named (code unsupported_version, bad_string,
/// bad_order or bad_value).
std::optional<CoeffError> validate(const CoefficientSet& set);

/// τ > 0, h ≠ 0 or c ≠ 0: terms only a format-2 blob carries.
bool has_dynamic_terms(const CoefficientSet& set);

/// The same set as format 1: τ, h, c and the rate estimate dropped (K0, K1 unchanged).
CoefficientSet as_format_1(CoefficientSet set);

/// K0(T) in g, evaluated at temp_c without clipping.
double bias_at_g(const CoefficientSet& set, double temp_c);

/// K1(T) in output unit per g, evaluated at temp_c without clipping.
double scale_factor_at(const CoefficientSet& set, double temp_c);

/// Forward model: raw output (output unit) of an instrument with these coefficients
/// seeing accel_g on its input axis at temp_c: K1(T)·(K0(T) + a_i), no clipping.
double predict_output(const CoefficientSet& set, double accel_g, double temp_c);

struct Compensated {
  double accel_g = 0.0;            ///< a_i, g
  double temp_used_c = 0.0;        ///< temperature the polynomials were evaluated at, °C
  bool temp_below_range = false;   ///< model temperature < cal_min_c (clipped to cal_min_c)
  bool temp_above_range = false;   ///< model temperature > cal_max_c (clipped to cal_max_c)
  bool terms_ignored = false;      ///< stateless compensate() on a set with τ, h or c
  bool rate_warmup = false;        ///< step(): less than half a rate window of readings yet
  double model_temp_c = 0.0;       ///< model temperature before clipping, °C
  double rate_c_per_min = 0.0;     ///< step(): trailing rate of the model temperature
  int branch = 0;                  ///< step(): +1 heating, −1 cooling, 0 soak / unknown
  bool temp_clipped() const { return temp_below_range || temp_above_range; }
  /// The C reference's flags word (ATS_COMP_FLAG_*: 1 below, 2 above, 4 ignored, 8 warm-up).
  unsigned flags() const;
};

/// Compensates one raw reading (output unit) taken at sensing-element temperature temp_c
/// (°C) into g: a_i = output / K1(T) − K0(T), T clipped to the calibrated range and flagged.
/// τ, h and c are not applied (terms_ignored says when the set has them: use
/// FirmwareCompensator). Errors: bad_input (output or temp_c not finite), scale_not_positive
/// (K1(T) <= 0). Does not validate `set`; call validate() once when the set is made or loaded.
[[nodiscard]] CoeffResult<Compensated> compensate(const CoefficientSet& set, double output, double temp_c);

/// A unit compensating its time series with everything `set` carries (the station's own
/// implementation of ats_coeff_compensate_step(), written independently of the C; the
/// equations are in ats_coeff.h): the lag τ on the temperature it reads, the trailing rate
/// (checkpoints every rate_window_s / kRateSlots, reference the newest at least one window
/// old, else the oldest; rate 0 until half a window has passed), branch from the deadband,
///     a_i = (output − K1_ref·(h·branch + c·rate)) / K1(T) − K0(T).
/// Holds a copy of the set; not thread-safe (one per unit, like the firmware's state).
class FirmwareCompensator {
 public:
  explicit FirmwareCompensator(CoefficientSet set);
  /// One reading at time_s (s, non-decreasing) with the unit's temperature reading temp_c.
  /// Errors: bad_input (non-finite), time_not_increasing, scale_not_positive; the state is
  /// unchanged on error.
  [[nodiscard]] CoeffResult<Compensated> step(double time_s, double output, double temp_c);
  /// Forget every reading (power-on).
  void reset();

 private:
  struct Checkpoint {
    double time_s, temp_c;
  };
  CoefficientSet set_;
  bool started_ = false;
  double last_time_s_ = 0.0, last_read_c_ = 0.0, model_c_ = 0.0;
  std::vector<Checkpoint> checkpoints_;  ///< oldest first, at most kRateSlots
};

}  // namespace ats::reports

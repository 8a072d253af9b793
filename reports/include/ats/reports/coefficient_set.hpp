// coefficient_set.hpp — the temperature-compensation coefficients of one accelerometer,
// as exported to firmware, and the compensation firmware applies with them.
//
// Model (DOMAIN.md notation):
//
//     output = K1(T) · (K0(T) + a_i)                                 (K2, δ ignored)
//     K0(T)  = Σ_{k=0..n} b_k · (T − T_ref)^k                        g, b_k in g/°C^k
//     K1(T)  = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)          output unit per g
//
// Compensation (what firmware runs):  a_i = output / K1(T) − K0(T), with T clipped to
// [cal_min_c, cal_max_c] and a flag raised when it was clipped.
//
// CoefficientSet is self-contained (no dependency on fit/ or db/): whoever converts a
// FitResult fills these fields. The limits below are those of blob format version 1.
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

struct CoefficientSet {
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

  bool operator==(const CoefficientSet&) const = default;
};

/// Checks every field against the limits above (and that all numbers are finite,
/// k1_ref > 0, cal_min_c < cal_max_c, created_unix_s a date in years 1970..9999). Returns nullopt when valid, else the first
/// problem with the field named (code bad_string, bad_order or bad_value).
std::optional<CoeffError> validate(const CoefficientSet& set);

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
  bool temp_below_range = false;   ///< temp_c < cal_min_c (clipped to cal_min_c)
  bool temp_above_range = false;   ///< temp_c > cal_max_c (clipped to cal_max_c)
  bool temp_clipped() const { return temp_below_range || temp_above_range; }
};

/// Compensates one raw reading (output unit) taken at sensing-element temperature temp_c
/// (°C) into g: a_i = output / K1(T) − K0(T), T clipped to the calibrated range and flagged.
/// Errors: bad_input (output or temp_c not finite), scale_not_positive (K1(T) <= 0).
/// Does not validate `set`; call validate() once when the set is made or loaded.
[[nodiscard]] CoeffResult<Compensated> compensate(const CoefficientSet& set, double output, double temp_c);

}  // namespace ats::reports

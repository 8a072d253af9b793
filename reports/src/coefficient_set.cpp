// coefficient_set.cpp — validation, forward model and compensation of a CoefficientSet.
//
// This is the station-side model the C reference (reports/firmware/ats_coeff.c) is checked
// against; it is written independently (explicit powers, not Horner) on purpose.
#include "ats/reports/coefficient_set.hpp"

#include <algorithm>
#include <cmath>

namespace ats::reports {

std::string_view to_string(CoeffErrorCode code) {
  switch (code) {
    case CoeffErrorCode::too_short: return "TOO_SHORT";
    case CoeffErrorCode::bad_magic: return "BAD_MAGIC";
    case CoeffErrorCode::unsupported_version: return "UNSUPPORTED_VERSION";
    case CoeffErrorCode::bad_order: return "BAD_ORDER";
    case CoeffErrorCode::truncated: return "TRUNCATED";
    case CoeffErrorCode::trailing_bytes: return "TRAILING_BYTES";
    case CoeffErrorCode::size_field: return "SIZE_FIELD";
    case CoeffErrorCode::crc_mismatch: return "CRC_MISMATCH";
    case CoeffErrorCode::reserved_nonzero: return "RESERVED_NONZERO";
    case CoeffErrorCode::bad_string: return "BAD_STRING";
    case CoeffErrorCode::bad_value: return "BAD_VALUE";
    case CoeffErrorCode::serial_mismatch: return "SERIAL_MISMATCH";
    case CoeffErrorCode::bad_input: return "BAD_INPUT";
    case CoeffErrorCode::scale_not_positive: return "SCALE_NOT_POSITIVE";
    case CoeffErrorCode::bad_json: return "BAD_JSON";
  }
  return "UNKNOWN";
}

namespace {

std::optional<CoeffError> check_text(const std::string& value, const char* field,
                                     std::size_t max_chars, bool required) {
  if (required && value.empty()) {
    return CoeffError{CoeffErrorCode::bad_string, std::string(field) + ": must not be empty"};
  }
  if (value.size() > max_chars) {
    return CoeffError{CoeffErrorCode::bad_string,
                      std::string(field) + ": " + std::to_string(value.size()) +
                          " characters, at most " + std::to_string(max_chars) + " allowed"};
  }
  for (std::size_t i = 0; i < value.size(); ++i) {
    const auto c = static_cast<unsigned char>(value[i]);
    if (c < 0x20 || c > 0x7E) {
      return CoeffError{CoeffErrorCode::bad_string,
                        std::string(field) + ": character " + std::to_string(i) +
                            " is not printable ASCII (0x20..0x7E)"};
    }
  }
  return std::nullopt;
}

std::optional<CoeffError> check_finite(double value, const std::string& field) {
  if (!std::isfinite(value)) {
    return CoeffError{CoeffErrorCode::bad_value, field + ": must be a finite number"};
  }
  return std::nullopt;
}

}  // namespace

std::optional<CoeffError> validate(const CoefficientSet& set) {
  if (auto e = check_text(set.device_serial, "device_serial", kMaxSerialChars, true)) return e;
  if (auto e = check_text(set.model, "model", kMaxModelChars, false)) return e;
  if (auto e = check_text(set.output_unit, "output_unit", kMaxUnitChars, false)) return e;
  if (auto e = check_text(set.fit_guid, "fit_guid", kMaxFitGuidChars, false)) return e;
  if (set.bias_g.empty() || set.bias_g.size() > kMaxBiasCoeffs) {
    return CoeffError{CoeffErrorCode::bad_order,
                      "bias_g: " + std::to_string(set.bias_g.size()) +
                          " coefficients, expected 1.." + std::to_string(kMaxBiasCoeffs)};
  }
  if (set.scale.size() > kMaxScaleCoeffs) {
    return CoeffError{CoeffErrorCode::bad_order,
                      "scale: " + std::to_string(set.scale.size()) +
                          " coefficients, expected 0.." + std::to_string(kMaxScaleCoeffs)};
  }
  if (auto e = check_finite(set.t_ref_c, "t_ref_c")) return e;
  if (auto e = check_finite(set.cal_min_c, "cal_min_c")) return e;
  if (auto e = check_finite(set.cal_max_c, "cal_max_c")) return e;
  if (auto e = check_finite(set.k1_ref, "k1_ref")) return e;
  for (std::size_t k = 0; k < set.bias_g.size(); ++k) {
    if (auto e = check_finite(set.bias_g[k], "bias_g[" + std::to_string(k) + "]")) return e;
  }
  for (std::size_t k = 0; k < set.scale.size(); ++k) {
    if (auto e = check_finite(set.scale[k], "scale[" + std::to_string(k) + "]")) return e;
  }
  if (!(set.k1_ref > 0.0)) {
    return CoeffError{CoeffErrorCode::bad_value, "k1_ref: must be > 0 (output unit per g)"};
  }
  if (!(set.cal_min_c < set.cal_max_c)) {
    return CoeffError{CoeffErrorCode::bad_value, "cal_min_c/cal_max_c: expected cal_min_c < cal_max_c"};
  }
  if (set.created_unix_s < 0 || set.created_unix_s > kMaxCreatedUnixS) {
    return CoeffError{CoeffErrorCode::bad_value,
                      "created_unix_s: " + std::to_string(set.created_unix_s) +
                          " s is not a date in 1970-01-01..9999-12-31 (expected 0.." +
                          std::to_string(kMaxCreatedUnixS) + " s since 1970-01-01T00:00:00Z)"};
  }
  return std::nullopt;
}

// K0(T) = Σ_{k=0..n} b_k · (T − T_ref)^k
double bias_at_g(const CoefficientSet& set, double temp_c) {
  const double dt = temp_c - set.t_ref_c;
  double sum = 0.0;
  for (std::size_t k = 0; k < set.bias_g.size(); ++k) {
    sum += set.bias_g[k] * std::pow(dt, static_cast<double>(k));
  }
  return sum;
}

// K1(T) = K1_ref · (1 + Σ_{k=1..m} s_k · (T − T_ref)^k)
double scale_factor_at(const CoefficientSet& set, double temp_c) {
  const double dt = temp_c - set.t_ref_c;
  double sum = 0.0;
  for (std::size_t k = 1; k <= set.scale.size(); ++k) {
    sum += set.scale[k - 1] * std::pow(dt, static_cast<double>(k));
  }
  return set.k1_ref * (1.0 + sum);
}

// output = K1(T) · (K0(T) + a_i)
double predict_output(const CoefficientSet& set, double accel_g, double temp_c) {
  return scale_factor_at(set, temp_c) * (bias_at_g(set, temp_c) + accel_g);
}

// a_i = output / K1(T) − K0(T), T clipped to [cal_min_c, cal_max_c] and flagged.
CoeffResult<Compensated> compensate(const CoefficientSet& set, double output, double temp_c) {
  if (!std::isfinite(output) || !std::isfinite(temp_c)) {
    return std::unexpected(CoeffError{CoeffErrorCode::bad_input,
                                      "compensate: output and temp_c must be finite numbers"});
  }
  Compensated r;
  r.temp_below_range = temp_c < set.cal_min_c;
  r.temp_above_range = temp_c > set.cal_max_c;
  r.temp_used_c = std::clamp(temp_c, set.cal_min_c, set.cal_max_c);
  const double k1 = scale_factor_at(set, r.temp_used_c);
  if (!(k1 > 0.0)) {
    return std::unexpected(CoeffError{CoeffErrorCode::scale_not_positive,
                                      "compensate: K1(T) = " + std::to_string(k1) + " at T = " +
                                          std::to_string(r.temp_used_c) + " degC, expected > 0"});
  }
  r.accel_g = output / k1 - bias_at_g(set, r.temp_used_c);
  return r;
}

}  // namespace ats::reports

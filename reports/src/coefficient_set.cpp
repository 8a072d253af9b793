// coefficient_set.cpp — validation, forward model and compensation of a CoefficientSet.
//
// This is the station-side model the C reference (reports/firmware/ats_coeff.c) is checked
// against; it is written independently (explicit powers, not Horner; std::exp for the lag; a
// checkpoint list for the rate) on purpose.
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
    case CoeffErrorCode::time_not_increasing: return "TIME_NOT_INCREASING";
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

std::optional<CoeffError> validate_format_2_fields(const CoefficientSet& set) {
  const std::pair<double, const char*> fields[] = {{set.tau_s, "tau_s"},
                                                   {set.hysteresis_g, "hysteresis_g"},
                                                   {set.rate_coeff_g_per_c_per_min, "rate_coeff_g_per_c_per_min"},
                                                   {set.rate_window_s, "rate_window_s"},
                                                   {set.rate_deadband_c_per_min, "rate_deadband_c_per_min"}};
  for (const auto& [v, name] : fields) {
    if (set.format_version == kFormatV1 && v != 0.0)
      return CoeffError{CoeffErrorCode::bad_value,
                        std::string(name) + ": blob format 1 cannot carry it (expected 0, or format_version 2)"};
    if (auto e = check_finite(v, name)) return e;
  }
  if (set.format_version == kFormatV1) return std::nullopt;
  if (!(set.tau_s >= 0.0)) return CoeffError{CoeffErrorCode::bad_value, "tau_s: must be >= 0 s (0: no lag)"};
  if (!(set.rate_window_s > 0.0))
    return CoeffError{CoeffErrorCode::bad_value, "rate_window_s: must be > 0 s in format 2"};
  if (!(set.rate_deadband_c_per_min >= 0.0))
    return CoeffError{CoeffErrorCode::bad_value, "rate_deadband_c_per_min: must be >= 0"};
  return std::nullopt;
}

}  // namespace

std::optional<CoeffError> validate(const CoefficientSet& set) {
  if (set.format_version != kFormatV1 && set.format_version != kFormatV2)
    return CoeffError{CoeffErrorCode::unsupported_version,
                      "format_version: " + std::to_string(set.format_version) + ", expected 1 or 2"};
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
  return validate_format_2_fields(set);
}

bool has_dynamic_terms(const CoefficientSet& set) {
  return set.tau_s > 0.0 || set.hysteresis_g != 0.0 || set.rate_coeff_g_per_c_per_min != 0.0;
}

CoefficientSet as_format_1(CoefficientSet set) {
  set.format_version = kFormatV1;
  set.tau_s = set.hysteresis_g = set.rate_coeff_g_per_c_per_min = 0.0;
  set.rate_window_s = set.rate_deadband_c_per_min = 0.0;
  return set;
}

unsigned Compensated::flags() const {
  return (temp_below_range ? 1u : 0u) | (temp_above_range ? 2u : 0u) | (terms_ignored ? 4u : 0u) |
         (rate_warmup ? 8u : 0u);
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

namespace {
// a_i = (output − offset) / K1(T) − K0(T), T = model_temp_c clipped to [cal_min_c, cal_max_c]
// and flagged; fills accel_g, the temperatures and the range flags of r.
std::optional<CoeffError> polynomial_compensation(const CoefficientSet& set, double output, double offset,
                                                  double model_temp_c, Compensated& r) {
  r.model_temp_c = model_temp_c;
  r.temp_below_range = model_temp_c < set.cal_min_c;
  r.temp_above_range = model_temp_c > set.cal_max_c;
  r.temp_used_c = std::clamp(model_temp_c, set.cal_min_c, set.cal_max_c);
  const double k1 = scale_factor_at(set, r.temp_used_c);
  if (!(k1 > 0.0)) {
    return CoeffError{CoeffErrorCode::scale_not_positive, "compensate: K1(T) = " + std::to_string(k1) + " at T = " +
                                                              std::to_string(r.temp_used_c) + " degC, expected > 0"};
  }
  r.accel_g = (output - offset) / k1 - bias_at_g(set, r.temp_used_c);
  return std::nullopt;
}
}  // namespace

// a_i = output / K1(T) − K0(T), T clipped to [cal_min_c, cal_max_c] and flagged.
CoeffResult<Compensated> compensate(const CoefficientSet& set, double output, double temp_c) {
  if (!std::isfinite(output) || !std::isfinite(temp_c)) {
    return std::unexpected(CoeffError{CoeffErrorCode::bad_input,
                                      "compensate: output and temp_c must be finite numbers"});
  }
  Compensated r;
  r.terms_ignored = has_dynamic_terms(set);
  if (auto e = polynomial_compensation(set, output, 0.0, temp_c, r)) return std::unexpected(*e);
  return r;
}

FirmwareCompensator::FirmwareCompensator(CoefficientSet set) : set_(std::move(set)) {}

void FirmwareCompensator::reset() {
  started_ = false;
  checkpoints_.clear();
}

// T_i = c_i + (T_{i−1} − c_{i−1})·e^{−h/τ} − (c_i − c_{i−1})·(τ/h)·(1 − e^{−h/τ}); T_0 = c_0;
// T = c when τ = 0 or h = 0. rate over checkpoints (see the header); then
// a_i = (output − K1_ref·(h·branch + c·rate)) / K1(T) − K0(T).
CoeffResult<Compensated> FirmwareCompensator::step(double time_s, double output, double temp_c) {
  if (!std::isfinite(time_s) || !std::isfinite(output) || !std::isfinite(temp_c))
    return std::unexpected(CoeffError{CoeffErrorCode::bad_input, "step: time_s, output and temp_c must be finite"});
  if (started_ && time_s < last_time_s_)
    return std::unexpected(CoeffError{CoeffErrorCode::time_not_increasing,
                                      "step: time " + std::to_string(time_s) + " s is before the previous reading (" +
                                          std::to_string(last_time_s_) + " s)"});
  double model_c = temp_c;
  const double h = time_s - last_time_s_;
  if (started_ && set_.tau_s > 0.0 && h > 0.0) {
    const double alpha = std::exp(-h / set_.tau_s);
    model_c = temp_c + (model_c_ - last_read_c_) * alpha - (temp_c - last_read_c_) * (set_.tau_s / h) * -std::expm1(-h / set_.tau_s);
  }
  std::vector<Checkpoint> cps = checkpoints_;
  Compensated r;
  if (set_.rate_window_s > 0.0) {
    const double window = set_.rate_window_s;
    if (cps.empty() || time_s - cps.back().time_s >= window / static_cast<double>(kRateSlots)) {
      cps.push_back({time_s, model_c});
      if (cps.size() > kRateSlots) cps.erase(cps.begin());
    }
    const Checkpoint* ref = &cps.front();
    for (auto it = cps.rbegin(); it != cps.rend(); ++it) {
      if (time_s - it->time_s >= window) {
        ref = &*it;
        break;
      }
    }
    const double span = time_s - ref->time_s;
    r.rate_warmup = !(span >= window / 2.0);
    r.rate_c_per_min = r.rate_warmup ? 0.0 : (model_c - ref->temp_c) / span * 60.0;
    r.branch = r.rate_c_per_min > set_.rate_deadband_c_per_min    ? 1
               : r.rate_c_per_min < -set_.rate_deadband_c_per_min ? -1
                                                                  : 0;
  }
  const double dynamic_g = set_.hysteresis_g * r.branch + set_.rate_coeff_g_per_c_per_min * r.rate_c_per_min;
  if (auto e = polynomial_compensation(set_, output, set_.k1_ref * dynamic_g, model_c, r)) return std::unexpected(*e);
  started_ = true;
  last_time_s_ = time_s;
  last_read_c_ = temp_c;
  model_c_ = model_c;
  checkpoints_ = std::move(cps);
  return r;
}

}  // namespace ats::reports

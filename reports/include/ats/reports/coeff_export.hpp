// coeff_export.hpp — coefficient sets as JSON (for tools) and as a C header (for builds).
//
// JSON document (docs/coefficients.md has the field table):
//   { "format": "ats.coefficients", "format_version": 1, "device_serial": "…", "model": "…",
//     "output_unit": "mA", "t_ref_c": 20.0, "cal_min_c": -40.0, "cal_max_c": 70.0,
//     "bias_g": [b_0, b_1, …], "k1_ref": 1.3, "scale": [s_1, s_2, …],
//     "fit_id": 42, "fit_guid": "…", "created_utc": "2026-12-13T18:00:00Z" }
// format_version 2 adds "tau_s", "hysteresis_g", "rate_coeff_g_per_c_per_min",
// "rate_window_s", "rate_deadband_c_per_min" (required in 2, refused in 1).
// Numbers are written so that they read back bit-exactly.
#pragma once

#include "ats/reports/error.hpp"
#include "ats/reports/coefficient_set.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>

namespace ats::reports {

/// The JSON document above (created_unix_s written as ISO-8601 UTC "created_utc").
nlohmann::json to_json(const CoefficientSet& set);

/// Reads the JSON document above. Unknown keys are rejected (typos must not pass
/// silently) except "comment". Fails with bad_json naming the key and the type expected,
/// or with validate()'s error. `source` (e.g. the file name) prefixes every message.
[[nodiscard]] CoeffResult<CoefficientSet> coefficient_set_from_json(const nlohmann::json& doc,
                                                                    std::string_view source = "json");

/// Parses `text` as JSON then as above; a syntax error names byte position.
[[nodiscard]] CoeffResult<CoefficientSet> coefficient_set_from_json_text(std::string_view text,
                                                                         std::string_view source = "json");

/// A self-contained C99 header: macros for every scalar field (format 2: also τ, h, c and the
/// rate estimate), `static const double` arrays of b_k and s_k (round-trip exact), and the
/// encoded blob as `static const unsigned char ats_coeff_blob[]` ready for ats_coeff_parse().
/// Fails like encode_blob().
[[nodiscard]] CoeffResult<std::string> to_c_header(const CoefficientSet& set);

/// "YYYY-MM-DDTHH:MM:SSZ" for seconds since 1970-01-01Z (proleptic Gregorian).
std::string format_utc(std::int64_t unix_s);

/// Inverse of format_utc(); nullopt unless `text` is exactly that form with valid fields.
std::optional<std::int64_t> parse_utc(std::string_view text);

}  // namespace ats::reports

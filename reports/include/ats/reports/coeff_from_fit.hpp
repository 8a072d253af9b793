// coeff_from_fit.hpp — a stored fit (fit JSON, docs/fit-json.md) turned into the
// CoefficientSet that firmware loads, or the reason it must not be.
//
// Mapping (DOMAIN.md notation; the fit and the blob share the same K0/K1 model):
//
//     K0(T) = Σ_{k=0..n} b_k · (T − T_ref)^k           fit "bias"[k].value        → bias_g[k]
//     K1(T) = K1_ref · (1 + Σ_{k=1..m} s_k·(T − T_ref)^k)
//                                                       "scale_factor.k1_ref".value → k1_ref
//                                                       "scale_factor.s"[k-1].value → scale[k-1]
//     T_ref                                             "t_ref_c"                   → t_ref_c
//     calibrated range = temperatures the fit's data covered
//                                                       "temp_range_c" [min, max]   → cal_min_c, cal_max_c
//     output unit                                       "output_unit"               → output_unit
//
//     format 2 only (blob format 2 carries what the fit found of the lag and the hysteresis):
//     lag τ (only when T is the lagged case temperature)  "tau_s".value when "temperature_source"
//                                                          is "case_lagged"            → tau_s (else 0)
//     hysteresis h, rate term c                           "hysteresis.h/c".value when
//                                                          estimated                   → hysteresis_g,
//                                                                                 rate_coeff_g_per_c_per_min
//     the unit's trailing rate estimate                   "firmware_rate" {window_s,
//                                                          deadband_c_per_min}, else the fit's
//                                                          defaults (FitOptions)       → rate_window_s,
//                                                                                 rate_deadband_c_per_min
//
// The format is 2 when the fit found τ, h or c (else 1), unless the caller asks for one.
// Serial and model come from the database's devices row, fit_id from the fits row and
// fit_guid from fit_identity() (fit time + CRC-32 of the stored JSON), created_unix_s from
// the fit's creation time: the same fit always gives the same bytes. Values are copied
// bit-exactly (the stored JSON reads back to the same doubles), so compensate() on the set
// equals ats::fit::compensate() on the fit.
//
// K2, δo and δp never travel to firmware, and τ, h, c not in format 1 (coefficient_set.hpp),
// so their status (often "undetermined" for a ±1 g run) does not block an export;
// not_exported_terms() lists them so the caller can say so.
#pragma once

#include "ats/db/records.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/reports/coefficient_set.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <expected>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::reports {

/// Why a fit cannot become a coefficient set.
enum class FitRefusal {
  bad_fit_json,          ///< the stored fit document lacks a field or has the wrong type
  serial_mismatch,       ///< the fit describes another device than the one asked for
  scale_not_determined,  ///< bias-only fit (one orientation): K1_ref was nominal, not measured
  undetermined_term,     ///< a b_k, K1_ref or s_k the data could not determine
  order_limit,           ///< more b_k / s_k than blob format version 1 holds (8 / 8)
  non_finite,            ///< an estimated value is null, NaN or infinite
  not_converged,         ///< the solver reported no convergence
  invalid_set,           ///< validate() refused the result (range empty, text too long, K1 <= 0)
};

/// Lower-case identifier, e.g. "undetermined_term".
std::string_view to_string(FitRefusal code);

struct FitRefusalError {
  FitRefusal code = FitRefusal::bad_fit_json;
  std::string message;  ///< one line: "fit 12 (SN-1): <what> — <why / what was expected>"
};

/// A CoefficientSet, or the refusal.
using SetFromFit = std::expected<CoefficientSet, FitRefusalError>;

/// What the database knows about a fit besides its JSON.
struct FitProvenance {
  std::uint64_t fit_id = 0;         ///< fits.id
  std::string fit_guid;             ///< identity written into the blob (fit_identity())
  std::string device_serial;        ///< devices.serial of fits.device_id; must equal the JSON's
  std::string model;                ///< devices.model
  std::int64_t created_unix_s = 0;  ///< when the fit was made, s since 1970Z (fits.created_at)
  /// Blob format to build: empty = 2 when the fit found τ, h or c, else 1.
  std::optional<std::uint16_t> format_version;
};

/// Builds the set from a fit document as written by ats::fit::to_json(). Checks, in order,
/// stopping at the first refusal: document shape (bad_fit_json: the key and type expected);
/// device_serial equal to provenance.device_serial (serial_mismatch); solver.converged not
/// false (not_converged); scale_factor.determined (scale_not_determined, with the nominal K1
/// used and K1_ref's reason); every b_k, K1_ref, s_k estimated (undetermined_term: name and
/// reason); a number for each (non_finite); 1..8 b_k and 0..8 s_k (order_limit); then
/// validate() (invalid_set). Keys the conversion does not use are ignored.
[[nodiscard]] SetFromFit coefficient_set_from_fit_json(const nlohmann::json& fit_doc, const FitProvenance& provenance);

/// Same, from a FitResult in memory (through ats::fit::to_json, so one code path).
[[nodiscard]] SetFromFit coefficient_set_from_fit(const fit::FitResult& fit, const FitProvenance& provenance);

/// Same, from a fits row and the devices row it belongs to: parses result_json
/// (bad_fit_json on a syntax error), refuses a fit whose device_id is another device
/// (serial_mismatch) or whose created_at is not an ISO-8601 UTC time (bad_fit_json), and
/// fills FitProvenance from the rows (fit_guid = fit_identity(fit), created_unix_s =
/// fits.created_at to the second).
[[nodiscard]] SetFromFit coefficient_set_from_fit_record(const db::FitRecord& fit, const db::DeviceRecord& device,
                                                         std::optional<std::uint16_t> format_version = {});

/// Seconds since 1970-01-01Z of an ATS time stamp "YYYY-MM-DDTHH:MM:SS[.fff]Z" (fraction
/// dropped); nullopt for anything else.
std::optional<std::int64_t> unix_seconds_of(std::string_view utc_iso8601);

/// The fit's identity as carried by the blob's fit_guid field (≤ 47 characters):
/// "<fits.created_at>/<CRC-32 of result_json, 8 hex>", e.g. "2026-12-13T18:20:00.123Z/1A2B3C4D".
/// Two fits with the same text and time have the same identity; any change to the stored
/// JSON changes it.
std::string fit_identity(const db::FitRecord& fit);

/// Terms of the fit document that a blob of `format_version` does not carry, with their
/// status, e.g. {"K2 undetermined (2 orientation(s), …)", "tau estimated", "h estimated"}
/// (τ, h, c estimated are carried by format 2, so listed only for format 1); terms absent
/// from the document or not_modelled are left out. For telling the user what firmware will
/// not compensate. Never fails (a malformed document gives fewer entries).
std::vector<std::string> not_exported_terms(const nlohmann::json& fit_doc, std::uint16_t format_version);

/// What a set makes firmware compensate, e.g. {"K0", "K1", "tau", "h"} ("tau", "h", "c" when
/// non-zero).
std::vector<std::string> compensated_terms(const CoefficientSet& set);

}  // namespace ats::reports

// coeff_from_fit.cpp — fit JSON (docs/fit-json.md) → CoefficientSet (see coeff_from_fit.hpp).
#include "ats/reports/coeff_from_fit.hpp"

#include "ats/fit/fit_json.hpp"
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"

#include <cmath>
#include <cstdio>
#include <span>

namespace ats::reports {

std::string_view to_string(FitRefusal code) {
  switch (code) {
    case FitRefusal::bad_fit_json: return "bad_fit_json";
    case FitRefusal::serial_mismatch: return "serial_mismatch";
    case FitRefusal::scale_not_determined: return "scale_not_determined";
    case FitRefusal::undetermined_term: return "undetermined_term";
    case FitRefusal::order_limit: return "order_limit";
    case FitRefusal::non_finite: return "non_finite";
    case FitRefusal::not_converged: return "not_converged";
    case FitRefusal::invalid_set: return "invalid_set";
  }
  return "unknown";
}

namespace {

using nlohmann::json;

/// doc[key] as text when it is a string, else "" (never throws).
std::string text(const json& doc, const char* key) {
  if (!doc.is_object()) return {};
  const auto it = doc.find(key);
  return it != doc.end() && it->is_string() ? it->get<std::string>() : std::string();
}

/// Collects the first refusal while the document is read; `where` prefixes every message.
class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}

  bool failed() const { return error_.has_value(); }
  FitRefusalError error() const { return *error_; }

  void refuse(FitRefusal code, const std::string& what) {
    if (!error_) error_ = FitRefusalError{code, where_ + ": " + what};
  }

  /// doc[key] when it is of the wanted kind, else a bad_fit_json refusal and nullptr.
  const json* member(const json& doc, const char* key, json::value_t kind, const char* expected,
                     const std::string& path = "") {
    if (failed()) return nullptr;
    const std::string name = path.empty() ? key : path + "." + key;
    if (!doc.is_object() || !doc.contains(key)) {
      refuse(FitRefusal::bad_fit_json, "fit JSON lacks \"" + name + "\" (expected " + expected + ")");
      return nullptr;
    }
    const json& v = doc.at(key);
    const bool ok = kind == json::value_t::number_float ? v.is_number() : v.type() == kind;
    if (!ok) {
      refuse(FitRefusal::bad_fit_json,
             "fit JSON \"" + name + "\" is " + v.type_name() + ", expected " + expected);
      return nullptr;
    }
    return &v;
  }

  /// The estimated value of a coefficient object, refusing when it has none.
  std::optional<double> coefficient(const json& c, const std::string& path, const std::string& expected_name) {
    if (failed()) return std::nullopt;
    if (!c.is_object()) {
      refuse(FitRefusal::bad_fit_json, "fit JSON \"" + path + "\" is not a coefficient object");
      return std::nullopt;
    }
    const std::string name = text(c, "name");
    if (name != expected_name) {
      refuse(FitRefusal::bad_fit_json,
             "fit JSON \"" + path + "\" is named \"" + name + "\", expected \"" + expected_name + "\"");
      return std::nullopt;
    }
    const std::string status = text(c, "status");
    const std::string reason = text(c, "reason");
    if (status != "estimated") {
      refuse(FitRefusal::undetermined_term,
             name + " is " + (status.empty() ? std::string("without status") : status) +
                 (reason.empty() ? std::string() : ": " + reason) + " — firmware needs every b_k, K1_ref, s_k");
      return std::nullopt;
    }
    if (!c.contains("value") || !c["value"].is_number()) {
      refuse(FitRefusal::non_finite, name + " is estimated but its value is " +
                                         (c.contains("value") ? c["value"].dump() : std::string("missing")) +
                                         " (expected a finite number)");
      return std::nullopt;
    }
    const double v = c["value"].get<double>();
    if (!std::isfinite(v)) {
      refuse(FitRefusal::non_finite, name + " = " + std::to_string(v) + " (expected a finite number)");
      return std::nullopt;
    }
    return v;
  }

 private:
  std::string where_;
  std::optional<FitRefusalError> error_;
};

/// A number at doc[key][sub] when it is one, else nullopt.
std::optional<double> number_at(const json& doc, const char* key, const char* sub) {
  if (!doc.is_object() || !doc.contains(key) || !doc[key].is_object()) return std::nullopt;
  const json& o = doc[key];
  if (!o.contains(sub) || !o[sub].is_number()) return std::nullopt;
  return o[sub].get<double>();
}

/// Value of an estimated coefficient object, else 0.
double estimated_or_zero(const json* c) {
  if (c == nullptr || !c->is_object() || text(*c, "status") != "estimated") return 0.0;
  return c->contains("value") && (*c)["value"].is_number() ? (*c)["value"].get<double>() : 0.0;
}

/// τ (only for the lagged case temperature), h, c and the trailing rate estimate (see the
/// header's mapping). Non-finite values are left for validate() to refuse.
void fill_dynamic_terms(const json& doc, CoefficientSet& set) {
  if (text(doc, "temperature_source") == "case_lagged")
    set.tau_s = number_at(doc, "tau_s", "value").value_or(0.0);
  const json* hyst = doc.contains("hysteresis") && doc["hysteresis"].is_object() ? &doc["hysteresis"] : nullptr;
  set.hysteresis_g = estimated_or_zero(hyst && hyst->contains("h") ? &(*hyst)["h"] : nullptr);
  set.rate_coeff_g_per_c_per_min = estimated_or_zero(hyst && hyst->contains("c") ? &(*hyst)["c"] : nullptr);
  const fit::FitOptions defaults;
  set.rate_window_s = number_at(doc, "firmware_rate", "window_s").value_or(defaults.rate_window_s);
  set.rate_deadband_c_per_min =
      number_at(doc, "firmware_rate", "deadband_c_per_min").value_or(defaults.rate_deadband_c_per_min);
}

std::string where_of(const FitProvenance& p) {
  return "fit " + std::to_string(p.fit_id) + " (" + p.device_serial + ")";
}

}  // namespace

SetFromFit coefficient_set_from_fit_json(const json& doc, const FitProvenance& p) {
  Reader r(where_of(p));
  using vt = json::value_t;
  if (!doc.is_object()) {
    r.refuse(FitRefusal::bad_fit_json, std::string("fit JSON is ") + doc.type_name() + ", expected an object");
    return std::unexpected(r.error());
  }
  const json* serial = r.member(doc, "device_serial", vt::string, "a string");
  const json* unit = r.member(doc, "output_unit", vt::string, "a string");
  const json* t_ref = r.member(doc, "t_ref_c", vt::number_float, "a number, degC");
  const json* range = r.member(doc, "temp_range_c", vt::array, "[min, max] in degC");
  const json* bias = r.member(doc, "bias", vt::array, "an array of coefficient objects b0..bn");
  const json* sf = r.member(doc, "scale_factor", vt::object, "an object");
  const json* determined = sf ? r.member(*sf, "determined", vt::boolean, "true/false", "scale_factor") : nullptr;
  const json* k1 = sf ? r.member(*sf, "k1_ref", vt::object, "a coefficient object", "scale_factor") : nullptr;
  const json* s = sf ? r.member(*sf, "s", vt::array, "an array of coefficient objects s1..sm", "scale_factor")
                     : nullptr;
  if (r.failed()) return std::unexpected(r.error());
  if (range->size() != 2 || !(*range)[0].is_number() || !(*range)[1].is_number()) {
    r.refuse(FitRefusal::bad_fit_json, "fit JSON \"temp_range_c\" is " + range->dump() +
                                           ", expected [min, max] as two numbers in degC");
    return std::unexpected(r.error());
  }

  // Does the fit describe the device asked for?
  if (serial->get<std::string>() != p.device_serial) {
    r.refuse(FitRefusal::serial_mismatch, "fit JSON is for device \"" + serial->get<std::string>() +
                                              "\", not \"" + p.device_serial + "\"");
    return std::unexpected(r.error());
  }
  // A fit the solver did not finish is not loaded into a unit.
  if (doc.contains("solver") && doc["solver"].is_object() && doc["solver"].contains("converged") &&
      doc["solver"]["converged"].is_boolean() && !doc["solver"]["converged"].get<bool>()) {
    const std::string msg = text(doc["solver"], "message");
    r.refuse(FitRefusal::not_converged,
             "the fit did not converge" + (msg.empty() ? std::string() : " (" + msg + ")") + "; fit again");
    return std::unexpected(r.error());
  }
  // Bias-only fit: the blob has no way to mark K1_ref as nominal, so firmware would treat an
  // assumed scale factor as measured. Refuse.
  if (!determined->get<bool>()) {
    std::string nominal = "unknown";
    if (sf->contains("nominal_k1_used") && (*sf)["nominal_k1_used"].is_number())
      nominal = (*sf)["nominal_k1_used"].dump() + " " + unit->get<std::string>() + "/g";
    const std::string why = text(*k1, "reason");
    r.refuse(FitRefusal::scale_not_determined,
             "scale factor not determined: " + (why.empty() ? std::string("K1_ref was not estimated") : why) +
                 "; the fit used the nominal K1 " + nominal +
                 ", which firmware would take as measured — test at two orientations (e.g. +1 g and -1 g) and fit again");
    return std::unexpected(r.error());
  }

  CoefficientSet set;
  set.device_serial = p.device_serial;
  set.model = p.model;
  set.output_unit = unit->get<std::string>();
  set.t_ref_c = t_ref->get<double>();
  set.cal_min_c = (*range)[0].get<double>();
  set.cal_max_c = (*range)[1].get<double>();
  set.fit_id = p.fit_id;
  set.fit_guid = p.fit_guid;
  set.created_unix_s = p.created_unix_s;
  for (std::size_t k = 0; k < bias->size() && !r.failed(); ++k) {
    if (auto v = r.coefficient((*bias)[k], "bias[" + std::to_string(k) + "]", "b" + std::to_string(k)))
      set.bias_g.push_back(*v);
  }
  if (auto v = r.coefficient(*k1, "scale_factor.k1_ref", "K1_ref")) set.k1_ref = *v;
  for (std::size_t k = 0; k < s->size() && !r.failed(); ++k) {
    if (auto v = r.coefficient((*s)[k], "scale_factor.s[" + std::to_string(k) + "]", "s" + std::to_string(k + 1)))
      set.scale.push_back(*v);
  }
  if (r.failed()) return std::unexpected(r.error());
  if (set.bias_g.empty() || set.bias_g.size() > kMaxBiasCoeffs) {
    r.refuse(FitRefusal::order_limit, std::to_string(set.bias_g.size()) + " bias terms b_k; blob format " +
                                          std::to_string(kBlobFormatVersion) + " holds 1.." +
                                          std::to_string(kMaxBiasCoeffs) + " (bias order 0.." +
                                          std::to_string(kMaxBiasCoeffs - 1) + ")");
    return std::unexpected(r.error());
  }
  if (set.scale.size() > kMaxScaleCoeffs) {
    r.refuse(FitRefusal::order_limit, std::to_string(set.scale.size()) + " scale terms s_k; blob format " +
                                          std::to_string(kBlobFormatVersion) + " holds 0.." +
                                          std::to_string(kMaxScaleCoeffs));
    return std::unexpected(r.error());
  }
  fill_dynamic_terms(doc, set);
  set.format_version = p.format_version.value_or(has_dynamic_terms(set) ? kFormatV2 : kFormatV1);
  if (set.format_version == kFormatV1) set = as_format_1(std::move(set));
  for (const double v : {set.t_ref_c, set.cal_min_c, set.cal_max_c}) {
    if (!std::isfinite(v)) {
      r.refuse(FitRefusal::non_finite, "t_ref_c or temp_range_c is not finite");
      return std::unexpected(r.error());
    }
  }
  if (auto e = validate(set)) {
    r.refuse(FitRefusal::invalid_set, e->message);
    return std::unexpected(r.error());
  }
  return set;
}

SetFromFit coefficient_set_from_fit(const fit::FitResult& fit, const FitProvenance& provenance) {
  return coefficient_set_from_fit_json(fit::to_json(fit), provenance);
}

std::string fit_identity(const db::FitRecord& fit) {
  const auto crc = crc32_ieee(std::span(reinterpret_cast<const std::uint8_t*>(fit.result_json.data()),
                                        fit.result_json.size()));
  char hex[9];
  std::snprintf(hex, sizeof hex, "%08X", static_cast<unsigned>(crc));
  // Keep within kMaxFitGuidChars: the time part is cut, never the hash.
  std::string time = fit.created_at_utc.substr(0, kMaxFitGuidChars - 9);
  for (char& c : time)
    if (c < 0x20 || c > 0x7E) c = '?';
  return time + "/" + hex;
}

std::optional<std::int64_t> unix_seconds_of(std::string_view utc) {
  // "YYYY-MM-DDTHH:MM:SS" then an optional ".fff…" then "Z"
  if (utc.size() < 20 || utc.back() != 'Z') return std::nullopt;
  const std::string_view tail = utc.substr(19, utc.size() - 20);
  if (!tail.empty() && (tail[0] != '.' || tail.size() < 2 ||
                        tail.substr(1).find_first_not_of("0123456789") != std::string_view::npos))
    return std::nullopt;
  return parse_utc(std::string(utc.substr(0, 19)) + "Z");
}

SetFromFit coefficient_set_from_fit_record(const db::FitRecord& fit, const db::DeviceRecord& device,
                                           std::optional<std::uint16_t> format_version) {
  FitProvenance p;
  p.fit_id = static_cast<std::uint64_t>(fit.id);
  p.fit_guid = fit_identity(fit);
  p.device_serial = device.serial;
  p.model = device.model;
  p.format_version = format_version;
  const std::string where = where_of(p);
  const auto created = unix_seconds_of(fit.created_at_utc);
  if (!created)
    return std::unexpected(FitRefusalError{FitRefusal::bad_fit_json, where + ": fits.created_at '" + fit.created_at_utc +
                                                                         "' is not YYYY-MM-DDTHH:MM:SS[.fff]Z"});
  p.created_unix_s = *created;
  if (fit.device_id && *fit.device_id != device.id) {
    return std::unexpected(FitRefusalError{FitRefusal::serial_mismatch,
                                           where + ": the fit belongs to device id " + std::to_string(*fit.device_id) +
                                               ", not to " + device.serial + " (id " + std::to_string(device.id) + ")"});
  }
  const json doc = json::parse(fit.result_json, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) {
    return std::unexpected(FitRefusalError{FitRefusal::bad_fit_json, where + ": fits.result_json is not valid JSON"});
  }
  return coefficient_set_from_fit_json(doc, p);
}

std::vector<std::string> compensated_terms(const CoefficientSet& set) {
  std::vector<std::string> out{"K0", "K1"};
  if (set.tau_s > 0.0) out.push_back("tau");
  if (set.hysteresis_g != 0.0) out.push_back("h");
  if (set.rate_coeff_g_per_c_per_min != 0.0) out.push_back("c");
  return out;
}

std::vector<std::string> not_exported_terms(const json& doc, std::uint16_t format_version) {
  std::vector<std::string> out;
  const bool lagged = text(doc, "temperature_source") == "case_lagged";
  auto add = [&](const json* c, bool carried_when_estimated = false) {
    if (c == nullptr || !c->is_object()) return;
    const std::string status = text(*c, "status");
    if (status != "estimated" && status != "undetermined") return;
    if (status == "estimated" && carried_when_estimated && format_version == kFormatV2) return;
    std::string line = text(*c, "name") + " " + status;
    if (status == "undetermined" && !text(*c, "reason").empty()) line += " (" + text(*c, "reason") + ")";
    out.push_back(line);
  };
  auto at = [&](const json& d, const char* key) -> const json* {
    return d.is_object() && d.contains(key) ? &d[key] : nullptr;
  };
  if (!doc.is_object()) return out;
  add(at(doc, "k2"));
  add(at(doc, "delta_o"));
  add(at(doc, "delta_p"));
  add(at(doc, "tau_s"), lagged);
  if (const json* h = at(doc, "hysteresis")) {
    add(at(*h, "h"), true);
    add(at(*h, "c"), true);
  }
  return out;
}

}  // namespace ats::reports

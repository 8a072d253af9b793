// coeff_json.cpp — CoefficientSet <-> JSON document (layout in coeff_export.hpp) and UTC text.
#include "ats/reports/coeff_export.hpp"

#include <chrono>
#include <cstdio>
#include <set>

namespace ats::reports {
namespace {

constexpr const char* kFormatName = "ats.coefficients";

/// Keys of format 2 only, with the set member each fills.
struct V2Key {
  const char* key;
  double CoefficientSet::*member;
};
constexpr V2Key kV2Keys[] = {{"tau_s", &CoefficientSet::tau_s},
                             {"hysteresis_g", &CoefficientSet::hysteresis_g},
                             {"rate_coeff_g_per_c_per_min", &CoefficientSet::rate_coeff_g_per_c_per_min},
                             {"rate_window_s", &CoefficientSet::rate_window_s},
                             {"rate_deadband_c_per_min", &CoefficientSet::rate_deadband_c_per_min}};

CoeffError json_error(std::string_view source, const std::string& msg) {
  return CoeffError{CoeffErrorCode::bad_json, std::string(source) + ": " + msg};
}

// Reads doc[key] into out; returns an error naming the key and the expected type.
std::optional<CoeffError> read_string(const nlohmann::json& doc, const char* key,
                                      std::string& out, std::string_view src) {
  if (!doc.contains(key)) return json_error(src, std::string("missing key \"") + key + "\" (string)");
  const auto& v = doc.at(key);
  if (!v.is_string()) return json_error(src, std::string("\"") + key + "\": expected a string");
  out = v.get<std::string>();
  return std::nullopt;
}

std::optional<CoeffError> read_number(const nlohmann::json& doc, const char* key, double& out,
                                      std::string_view src) {
  if (!doc.contains(key)) return json_error(src, std::string("missing key \"") + key + "\" (number)");
  const auto& v = doc.at(key);
  if (!v.is_number()) return json_error(src, std::string("\"") + key + "\": expected a number");
  out = v.get<double>();
  return std::nullopt;
}

std::optional<CoeffError> read_array(const nlohmann::json& doc, const char* key,
                                     std::vector<double>& out, std::string_view src) {
  if (!doc.contains(key)) return json_error(src, std::string("missing key \"") + key + "\" (array of numbers)");
  const auto& v = doc.at(key);
  if (!v.is_array()) return json_error(src, std::string("\"") + key + "\": expected an array of numbers");
  out.clear();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v[i].is_number()) {
      return json_error(src, std::string("\"") + key + "\"[" + std::to_string(i) + "]: expected a number");
    }
    out.push_back(v[i].get<double>());
  }
  return std::nullopt;
}

}  // namespace

std::string format_utc(std::int64_t unix_s) {
  using namespace std::chrono;
  const sys_seconds tp{seconds{unix_s}};
  const auto day = floor<days>(tp);
  const year_month_day ymd{day};
  const hh_mm_ss hms{tp - day};
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02uT%02d:%02d:%02dZ", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()),
                static_cast<int>(hms.hours().count()), static_cast<int>(hms.minutes().count()),
                static_cast<int>(hms.seconds().count()));
  return buf;
}

std::optional<std::int64_t> parse_utc(std::string_view text) {
  using namespace std::chrono;
  int y = 0;
  unsigned mo = 0, d = 0, h = 0, mi = 0, s = 0;
  char z = 0;
  int consumed = 0;
  const std::string t(text);
  if (t.size() != 20 ||
      std::sscanf(t.c_str(), "%4d-%2u-%2uT%2u:%2u:%2u%c%n", &y, &mo, &d, &h, &mi, &s, &z, &consumed) != 7 ||
      consumed != 20 || z != 'Z' || h > 23 || mi > 59 || s > 59) {
    return std::nullopt;
  }
  const year_month_day ymd{year{y}, month{mo}, day{d}};
  if (!ymd.ok()) return std::nullopt;
  const auto tp = sys_days{ymd} + hours{h} + minutes{mi} + seconds{s};
  return tp.time_since_epoch().count();
}

nlohmann::json to_json(const CoefficientSet& set) {
  nlohmann::json doc{
      {"format", kFormatName},
      {"format_version", set.format_version},
      {"device_serial", set.device_serial},
      {"model", set.model},
      {"output_unit", set.output_unit},
      {"t_ref_c", set.t_ref_c},
      {"cal_min_c", set.cal_min_c},
      {"cal_max_c", set.cal_max_c},
      {"bias_g", set.bias_g},
      {"k1_ref", set.k1_ref},
      {"scale", set.scale},
      {"fit_id", set.fit_id},
      {"fit_guid", set.fit_guid},
      {"created_utc", format_utc(set.created_unix_s)},
  };
  if (set.format_version == kFormatV2)
    for (const V2Key& k : kV2Keys) doc[k.key] = set.*k.member;
  return doc;
}

CoeffResult<CoefficientSet> coefficient_set_from_json(const nlohmann::json& doc,
                                                      std::string_view src) {
  if (!doc.is_object()) return std::unexpected(json_error(src, "expected a JSON object at top level"));
  if (!doc.contains("format_version") || !doc["format_version"].is_number_integer() ||
      (doc["format_version"].get<long long>() != kFormatV1 && doc["format_version"].get<long long>() != kFormatV2)) {
    return std::unexpected(json_error(src, "\"format_version\": expected the integer 1 or 2"));
  }
  const auto version = static_cast<std::uint16_t>(doc["format_version"].get<long long>());
  std::set<std::string> known{
      "format",   "format_version", "device_serial", "model",  "output_unit",
      "t_ref_c",  "cal_min_c",      "cal_max_c",     "bias_g", "k1_ref",
      "scale",    "fit_id",         "fit_guid",      "created_utc", "comment"};
  if (version == kFormatV2)
    for (const V2Key& k : kV2Keys) known.insert(k.key);
  for (const auto& item : doc.items()) {
    if (!known.contains(item.key()))
      return std::unexpected(json_error(src, "unknown key \"" + item.key() + "\" for format_version " +
                                                 std::to_string(version)));
  }
  std::string format;
  if (auto e = read_string(doc, "format", format, src)) return std::unexpected(*e);
  if (format != kFormatName) {
    return std::unexpected(json_error(src, "\"format\": \"" + format + "\", expected \"" + kFormatName + "\""));
  }
  CoefficientSet s;
  s.format_version = version;
  if (version == kFormatV2)
    for (const V2Key& k : kV2Keys)
      if (auto e = read_number(doc, k.key, s.*k.member, src)) return std::unexpected(*e);
  if (auto e = read_string(doc, "device_serial", s.device_serial, src)) return std::unexpected(*e);
  if (auto e = read_string(doc, "model", s.model, src)) return std::unexpected(*e);
  if (auto e = read_string(doc, "output_unit", s.output_unit, src)) return std::unexpected(*e);
  if (auto e = read_number(doc, "t_ref_c", s.t_ref_c, src)) return std::unexpected(*e);
  if (auto e = read_number(doc, "cal_min_c", s.cal_min_c, src)) return std::unexpected(*e);
  if (auto e = read_number(doc, "cal_max_c", s.cal_max_c, src)) return std::unexpected(*e);
  if (auto e = read_array(doc, "bias_g", s.bias_g, src)) return std::unexpected(*e);
  if (auto e = read_number(doc, "k1_ref", s.k1_ref, src)) return std::unexpected(*e);
  if (auto e = read_array(doc, "scale", s.scale, src)) return std::unexpected(*e);
  if (!doc.contains("fit_id") || !doc["fit_id"].is_number_unsigned()) {
    return std::unexpected(json_error(src, "\"fit_id\": expected a non-negative integer"));
  }
  s.fit_id = doc["fit_id"].get<std::uint64_t>();
  if (auto e = read_string(doc, "fit_guid", s.fit_guid, src)) return std::unexpected(*e);
  std::string created;
  if (auto e = read_string(doc, "created_utc", created, src)) return std::unexpected(*e);
  const auto created_s = parse_utc(created);
  if (!created_s) {
    return std::unexpected(json_error(src, "\"created_utc\": \"" + created + "\", expected YYYY-MM-DDTHH:MM:SSZ"));
  }
  s.created_unix_s = *created_s;
  if (auto e = validate(s)) return std::unexpected(CoeffError{e->code, std::string(src) + ": " + e->message});
  return s;
}

CoeffResult<CoefficientSet> coefficient_set_from_json_text(std::string_view text,
                                                           std::string_view src) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return std::unexpected(json_error(src, std::string("not valid JSON at byte ") + std::to_string(e.byte) +
                                               ": " + e.what()));
  }
  return coefficient_set_from_json(doc, src);
}

}  // namespace ats::reports

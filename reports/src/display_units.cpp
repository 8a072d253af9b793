// display_units.cpp — stored units to the units a person reads; σ-matched rounding.
#include "ats/reports/display_units.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ats::reports {
namespace {

constexpr double kMicro = 1e6;  // g → µg, 1/°C → ppm/°C, rad → µrad
constexpr int kMaxDecimals = 12;

bool starts_with(std::string_view s, std::string_view head) { return s.substr(0, head.size()) == head; }

/// "/degC^k" or "/°C^k" tail → "/°C" + superscript k ("" when the tail is not a temperature power).
std::optional<std::string> per_degc_power(std::string_view tail) {
  for (std::string_view c : {std::string_view("/degC"), std::string_view("/°C")}) {
    if (!starts_with(tail, c)) continue;
    std::string_view rest = tail.substr(c.size());
    if (rest.empty()) return std::string("/°C");
    if (rest.size() == 2 && rest[0] == '^' && rest[1] >= '2' && rest[1] <= '9') {
      static const char* const kSuperscript[] = {"", "", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
      return std::string("/°C") + kSuperscript[rest[1] - '0'];
    }
  }
  return std::nullopt;
}

}  // namespace

DisplayUnit display_unit(std::string_view u) {
  if (u == "g") return {"µg", kMicro};
  if (u == "g/g^2" || u == "g/g²") return {"µg/g²", kMicro};
  if (u == "rad") return {"µrad", kMicro};
  if (u == "degC") return {"°C", 1.0};
  if (u == "ug") return {"µg", 1.0};
  if (starts_with(u, "g/"))
    if (auto p = per_degc_power(u.substr(1))) return {"µg" + *p, kMicro};
  if (starts_with(u, "1/"))
    if (auto p = per_degc_power(u.substr(1))) return {"ppm" + *p, kMicro};
  return {std::string(u), 1.0};
}

bool is_scale_factor_unit(std::string_view u) {
  return u.size() > 2 && u.substr(u.size() - 2) == "/g" && !starts_with(u, "g/");
}

double relative_ppm(double value, double reference) {
  if (!(std::isfinite(reference) && reference != 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return (value / reference - 1.0) * kMicro;
}

std::optional<int> decimals_for_sigma(double sigma) {
  if (!(std::isfinite(sigma) && sigma > 0.0)) return std::nullopt;
  const int d = 1 - static_cast<int>(std::floor(std::log10(sigma)));
  return std::clamp(d, 0, kMaxDecimals);
}

std::string format_fixed(double value, int decimals) {
  if (!std::isfinite(value)) return "\u2014";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, kMaxDecimals), value);
  std::string s = buf;
  // "-0", "-0.00": a rounded zero has no sign.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

std::string format_plain(double value, int significant) {
  if (!std::isfinite(value)) return "\u2014";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant, 1, 17), value);
  if (std::fabs(value) >= 1.0 && std::string_view(buf).find('e') != std::string_view::npos)
    std::snprintf(buf, sizeof buf, "%.0f", value);
  return buf;
}

namespace {
std::string format_significant(double value, int significant) {
  if (!std::isfinite(value)) return "\u2014";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant, 1, 17), value);
  return buf;
}
}  // namespace

std::string format_with_sigma(double value, std::optional<double> sigma, int fallback_significant) {
  const std::optional<int> d = sigma ? decimals_for_sigma(*sigma) : std::nullopt;
  if (!d) return format_significant(value, fallback_significant);
  return format_fixed(value, *d) + " \u00b1 " + format_fixed(*sigma, *d);
}

std::string format_like_sigma(double value, double sigma, int fallback_significant) {
  const std::optional<int> d = decimals_for_sigma(sigma);
  return d ? format_fixed(value, *d) : format_significant(value, fallback_significant);
}

ParameterDisplay parameter_display(std::string_view name, std::string_view stored_unit) {
  ParameterDisplay p;
  if (is_scale_factor_unit(stored_unit)) {
    p.relative = true;
    p.unit = "ppm";
  } else {
    const DisplayUnit du = display_unit(stored_unit);
    p.unit = du.unit;
    p.scale = du.scale;
  }
  struct Title {
    std::string_view name, title;
  };
  static constexpr Title kTitles[] = {
      {"bias_tref_g", "bias at T_ref"},   {"sf_tref", "scale factor at T_ref"}, {"tau_s", "lag \u03c4"},
      {"hysteresis_g", "hysteresis h"},   {"residual_rms_ug", "residual rms"},
      {"bias_instability_ug", "bias instability"}};
  for (const Title& t : kTitles)
    if (t.name == name) p.title = t.title;
  // bias_b<k>_g_per_c…, sf_s<k>_per_c…: the polynomial coefficients
  if (p.title.empty() && name.size() > 6 && name.substr(0, 6) == "bias_b") p.title = "bias TC b" + std::string(name.substr(6, 1));
  if (p.title.empty() && name.size() > 4 && name.substr(0, 4) == "sf_s") p.title = "SF TC s" + std::string(name.substr(4, 1));
  if (p.title.empty()) p.title = std::string(name);
  return p;
}

double to_display(const ParameterDisplay& p, double stored, double reference) {
  return p.relative ? relative_ppm(stored, reference) : stored * p.scale;
}

double spread_to_display(const ParameterDisplay& p, double stored_spread, double reference) {
  if (!p.relative) return stored_spread * std::fabs(p.scale);
  return std::isfinite(reference) && reference != 0.0 ? stored_spread / std::fabs(reference) * kMicro
                                                      : std::numeric_limits<double>::quiet_NaN();
}

std::string parameter_text(const ParameterDisplay& p, std::string_view stored_unit, double stored, bool is_spread,
                           double reference) {
  if (!p.relative) return format_plain(stored * p.scale, 4) + (p.unit.empty() ? "" : " " + p.unit);
  if (is_spread && std::isfinite(reference) && reference != 0.0)
    return format_plain(stored / std::fabs(reference) * kMicro, 3) + " ppm";
  return format_plain(stored, 8) + " " + std::string(stored_unit);
}

SeriesDisplay series_display(const ParameterDisplay& p, double reference, std::string_view stored_unit,
                             bool values_are_differences) {
  SeriesDisplay d;
  d.unit = p.unit;
  if (!p.relative) {
    d.factor = p.scale;
    return d;
  }
  const bool usable = std::isfinite(reference) && reference != 0.0;
  d.factor = usable ? kMicro / std::fabs(reference) : std::numeric_limits<double>::quiet_NaN();
  d.offset = values_are_differences ? 0.0 : reference;
  char ref[48];
  std::snprintf(ref, sizeof ref, "%.8g", reference);
  d.note = "ppm of " + std::string(ref) + " " + std::string(stored_unit);
  return d;
}

std::string coefficient_display(const fit::Coefficient& c, bool with_unit) {
  if (c.status != fit::TermStatus::estimated || !c.value)
    return std::string(c.status == fit::TermStatus::undetermined ? "undetermined" : "not modelled") +
           (c.reason.empty() ? "" : ": " + c.reason);
  const DisplayUnit du = display_unit(c.unit);
  const double v = *c.value * du.scale;
  std::string s = format_with_sigma(v, c.sigma ? std::optional<double>(*c.sigma * du.scale) : std::nullopt, 5);
  if (v > 0.0 && du.scale != 1.0 && s[0] != '0') s.insert(0, "+");  // signed small quantities (µg, ppm)
  return with_unit && !du.unit.empty() ? s + " " + du.unit : s;
}

}  // namespace ats::reports

// display_units.hpp — the one set of units a person reads, and numbers rounded to what σ allows.
//
// The store, the fit JSON and every --json / --csv output keep raw values in the stored
// unit (g, g/°C^k, 1/°C^k, mA/g, s; the unit is in the key or beside the value). Wherever
// a person reads a number (HTML reports, the trend page, `ats trend` / `ats fit` text) it
// is shown in these display units:
//
//   stored                    shown        factor
//   g                         µg           1e6
//   g/degC^k  (g/°C^k)        µg/°C^k      1e6
//   1/degC^k  (1/°C^k)        ppm/°C^k     1e6      (scale-factor coefficients s_k)
//   g/g^2                     µg/g²        1e6      (K2)
//   rad                       µrad         1e6      (misalignments δo, δp)
//   degC                      °C           1
//   ug, ppm, s, °C, mA, mA/g  unchanged    1
//
// An absolute scale factor (a unit ending in "/g", e.g. K1 in mA/g) reads as ppm only
// against a reference: relative_ppm() below (e.g. the chart's centre line).
//
// Digits follow the uncertainty: σ is shown with two significant digits and the value is
// rounded to the same decimal place (value 12.3456 µg, σ 0.42 µg → "12.35 ± 0.42 µg").
#pragma once

#include "ats/fit/fit_types.hpp"

#include <optional>
#include <string>
#include <string_view>

namespace ats::reports {

/// How a stored unit is shown: display value = stored value · scale.
struct DisplayUnit {
  std::string unit;    ///< e.g. "µg/°C²"
  double scale = 1.0;  ///< factor from the stored unit
};

/// The display unit of a stored unit (table above). Unknown units are shown as they are.
DisplayUnit display_unit(std::string_view stored_unit);

/// True for an absolute scale factor ("mA/g", "V/g": a unit ending in "/g", not "g/g^2").
bool is_scale_factor_unit(std::string_view stored_unit);

/// (value / reference − 1) · 1e6, ppm; NaN when reference is 0 or not finite.
double relative_ppm(double value, double reference);

/// Decimals that give σ two significant digits: max(0, 1 − floor(log10 |σ|)), capped at 12.
/// σ ≤ 0 or not finite → nullopt (no uncertainty to follow).
std::optional<int> decimals_for_sigma(double sigma);

/// value with `decimals` decimals ("%.*f", ASCII '-'); NaN / inf → "—"; −0 prints as 0.
std::string format_fixed(double value, int decimals);

/// `significant` significant digits without an exponent for |value| ≥ 1 (16897 with 3
/// digits is "16897", not "1.69e+04"); small values as %g would print them. NaN → "—".
std::string format_plain(double value, int significant);

/// "value ± σ" in display numbers (already scaled), rounded as described above; without σ
/// (nullopt, ≤ 0 or not finite) the value alone with `fallback_significant` significant digits.
std::string format_with_sigma(double value, std::optional<double> sigma, int fallback_significant = 4);

/// A value rounded to the decimal place of a σ shown with two significant digits (e.g. the
/// values of a series whose spread is `sigma`); fallback_significant digits when σ is unusable.
std::string format_like_sigma(double value, double sigma, int fallback_significant = 4);

/// How a per-run parameter (run_parameters.name, stored unit) is shown: a title for people
/// and its display unit; a scale factor (unit "…/g") as ppm relative to a reference (the
/// series' centre or mean), everything else through display_unit().
///   bias_tref_g → "bias at T_ref" µg;  sf_tref (mA/g) → "scale factor at T_ref" ppm of the reference;
///   bias_b1_g_per_c → "bias TC b1" µg/°C;  sf_s1_per_c → "SF TC s1" ppm/°C;  tau_s → "lag τ" s;
///   hysteresis_g → "hysteresis h" µg;  residual_rms_ug → "residual rms" µg;
///   bias_instability_ug → "bias instability" µg; any other name is its own title.
struct ParameterDisplay {
  std::string title;
  std::string unit;         ///< display unit ("ppm" for a relative scale factor)
  double scale = 1.0;       ///< display = stored · scale (absolute parameters)
  bool relative = false;    ///< display = relative_ppm(stored, reference)
};
ParameterDisplay parameter_display(std::string_view name, std::string_view stored_unit);

/// A stored value / spread of the parameter in display numbers (reference for relative ones).
double to_display(const ParameterDisplay& p, double stored, double reference);
double spread_to_display(const ParameterDisplay& p, double stored_spread, double reference);

/// A series of a parameter on screen: display = (stored − offset) · factor. Absolute
/// parameters: offset 0, factor = ParameterDisplay::scale. A relative (scale-factor)
/// parameter: ppm of `reference` — offset = reference for values that are the parameter
/// itself, offset = 0 for differences already taken (centred values, moving ranges),
/// factor = 1e6 / |reference|; `note` says what the ppm are of.
struct SeriesDisplay {
  std::string unit;
  double offset = 0.0;
  double factor = 1.0;
  std::string note;  ///< "" or "ppm of 1.2634521 mA/g"
  double value(double stored) const { return (stored - offset) * factor; }
  double spread(double stored) const { return stored * factor; }
};
/// `values_are_differences`: the charted values are already differences (centred on a mean).
SeriesDisplay series_display(const ParameterDisplay& p, double reference, std::string_view stored_unit,
                             bool values_are_differences);

/// One stored number of a parameter for people, with its unit: absolute parameters in
/// display units ("%.4g µg"); a relative (scale-factor) value in the stored unit with 8
/// significant digits ("1.2634521 mA/g"), a relative spread or difference in ppm of
/// `reference` ("12.3 ppm"; the stored unit when the reference is unusable).
std::string parameter_text(const ParameterDisplay& p, std::string_view stored_unit, double stored, bool is_spread,
                           double reference);

/// A fit coefficient for people: "+12.3 ± 0.4 µg/°C" in display units (value ± σ rounded
/// as above, with its sign), "undetermined: <reason>" or "not modelled". `with_unit` false
/// leaves the unit out (tables with a unit column).
std::string coefficient_display(const fit::Coefficient& c, bool with_unit = true);

}  // namespace ats::reports

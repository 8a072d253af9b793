#include "ats/station/run/verdict.hpp"

#include "ats/fit/units.hpp"
#include "ats/input/enum_names.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::station {

namespace {

constexpr double kMgPerG = 1e3, kUgPerG = 1e6, kPpm = 1e6;

VerdictCheck limit_check(std::string name, double value, double limit, std::string unit,
                         const std::string& what) {
  VerdictCheck c{std::move(name), value <= limit ? CheckStatus::pass : CheckStatus::fail, value, limit,
                 std::move(unit), ""};
  char buf[320];
  const std::string shown(fit::unit_text(c.unit));  // the unit key stays in c.unit (JSON)
  std::snprintf(buf, sizeof buf, "%s %.4g %s (limit %.4g)", what.c_str(), value, shown.c_str(), limit);
  c.detail = buf;
  return c;
}

/// |coefficient|·scale against the limit; a coefficient the fit did not estimate is judged as 0.
VerdictCheck coefficient_check(std::string name, const std::optional<double>& v, double scale, double limit,
                               std::string unit, const char* what, const char* term) {
  VerdictCheck c = limit_check(std::move(name), v ? std::abs(*v) * scale : 0.0, limit, std::move(unit), what);
  if (!v) c.detail += std::string("; ") + term + " not estimated by the fit: 0 used (what firmware compensates)";
  return c;
}

constexpr input::EnumNames<CheckStatus, 3> kCheckStatus{{
    {CheckStatus::pass, "pass"},
    {CheckStatus::fail, "fail"},
    {CheckStatus::not_evaluated, "not_evaluated"},
}};
constexpr input::EnumNames<OverallVerdict, 3> kOverallVerdict{{
    {OverallVerdict::pass, "pass"},
    {OverallVerdict::fail, "fail"},
    {OverallVerdict::inconclusive, "inconclusive"},
}};

std::optional<CheckStatus> parse_status(const std::string& s) { return input::value_named(kCheckStatus, s); }

}  // namespace

std::string to_string(CheckStatus s) { return std::string(input::name_of(kCheckStatus, s, "?")); }

std::string to_string(OverallVerdict v) { return std::string(input::name_of(kOverallVerdict, v, "?")); }

VerdictOptions verdict_options_from_plan(const Plan& plan) {
  VerdictOptions o;
  o.min_dut_temp_c = plan.limits.min_dut_temp_c;
  o.max_dut_temp_c = plan.limits.max_dut_temp_c;
  return o;
}

std::vector<VerdictCheck> acceptance_checks(const AcceptanceInputs& in, const AcceptanceLimits& a) {
  std::vector<VerdictCheck> out;
  out.push_back(coefficient_check("abs_bias", in.bias_g, kMgPerG, a.max_abs_bias_mg, "mg", "|b0|", "b0"));
  out.push_back(
      coefficient_check("bias_tc", in.bias_tc_g_per_c, kUgPerG, a.max_bias_tc_ug_per_c, "ug_per_c", "|b1|", "b1"));
  out.push_back(coefficient_check("sf_tc", in.sf_tc_per_c, kPpm, a.max_sf_tc_ppm_per_c, "ppm_per_c", "|s1|", "s1"));
  const std::string what = in.firmware_what.empty() ? std::string() : " (" + in.firmware_what + ")";
  if (in.firmware_residual_ug) {
    out.push_back(
        limit_check("residual", *in.firmware_residual_ug, a.max_residual_ug, "ug", "firmware residual" + what + " rms"));
  } else {
    out.push_back({"residual", CheckStatus::not_evaluated, 0.0, a.max_residual_ug, "ug",
                   "no firmware residual: " + (in.unavailable.empty() ? std::string("not computed") : in.unavailable)});
  }
  if (in.noise_ug) {
    out.push_back(limit_check("noise", *in.noise_ug, a.max_noise_ug, "ug", "firmware residual noise"));
  } else {
    out.push_back({"noise", CheckStatus::not_evaluated, 0.0, a.max_noise_ug, "ug",
                   "no firmware residual: " + (in.unavailable.empty() ? std::string("not computed") : in.unavailable)});
  }
  return out;
}

nlohmann::json to_json(const std::vector<VerdictCheck>& checks) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : checks)
    out.push_back({{"name", c.name}, {"status", to_string(c.status)}, {"value", c.value}, {"limit", c.limit},
                   {"unit", c.unit}, {"detail", c.detail}});
  return out;
}

std::vector<VerdictCheck> checks_from_json(const nlohmann::json& checks) {
  std::vector<VerdictCheck> out;
  if (!checks.is_array()) return out;
  for (const auto& j : checks) {
    VerdictCheck c;
    const auto text = [&](const char* k) {
      return j.is_object() && j.contains(k) && j[k].is_string() ? j[k].get<std::string>() : std::string();
    };
    const auto number = [&](const char* k) {
      return j.is_object() && j.contains(k) && j[k].is_number() ? j[k].get<double>() : 0.0;
    };
    c.name = text("name");
    c.value = number("value");
    c.limit = number("limit");
    c.unit = text("unit");
    c.detail = text("detail");
    const auto st = parse_status(text("status"));
    c.status = st.value_or(CheckStatus::not_evaluated);
    if (!st || c.name.empty()) c.detail = "stored check unreadable: " + j.dump();
    out.push_back(std::move(c));
  }
  return out;
}

nlohmann::json to_json(const DeviceVerdict& v) {
  return {{"serial", v.serial}, {"overall", to_string(v.overall)}, {"checks", to_json(v.checks)}};
}

DeviceVerdict evaluate_device(const DeviceData& data, const VerdictOptions& o) {
  DeviceVerdict v;
  v.serial = data.serial;

  std::size_t valid = 0, out_of_band = 0;
  double worst_c = 0.0;
  for (const auto& r : data.readings) {
    if (!r.valid) continue;
    ++valid;
    if (r.temp_c < o.min_dut_temp_c || r.temp_c > o.max_dut_temp_c) {
      if (out_of_band == 0 || std::abs(r.temp_c) > std::abs(worst_c)) worst_c = r.temp_c;
      ++out_of_band;
    }
  }
  {
    const double fraction =
        data.expected_readings > 0 ? static_cast<double>(valid) / static_cast<double>(data.expected_readings) : 0.0;
    // Too few readings do not show the unit is bad (a loose cable, a lost
    // link): the device cannot be judged — inconclusive, not fail.
    VerdictCheck c{"completeness", fraction >= o.min_completeness ? CheckStatus::pass : CheckStatus::not_evaluated,
                   fraction, o.min_completeness, "fraction", ""};
    c.detail = std::to_string(valid) + " of " + std::to_string(data.expected_readings) + " readings valid";
    if (c.status != CheckStatus::pass) c.detail += ": too many missing to judge the device";
    v.checks.push_back(c);
  }
  {
    VerdictCheck c{"temp_band", out_of_band == 0 ? CheckStatus::pass : CheckStatus::fail,
                   static_cast<double>(out_of_band), 0.0, "readings", ""};
    char buf[160];
    if (out_of_band == 0)
      std::snprintf(buf, sizeof buf, "all readings inside [%.1f, %.1f] °C", o.min_dut_temp_c, o.max_dut_temp_c);
    else
      std::snprintf(buf, sizeof buf, "%zu readings outside [%.1f, %.1f] °C (e.g. %.2f °C)", out_of_band,
                    o.min_dut_temp_c, o.max_dut_temp_c, worst_c);
    c.detail = buf;
    v.checks.push_back(c);
  }
  v.overall = overall_of(v.checks);
  return v;
}

OverallVerdict overall_of(const std::vector<VerdictCheck>& checks) {
  const bool any_fail =
      std::any_of(checks.begin(), checks.end(), [](const VerdictCheck& c) { return c.status == CheckStatus::fail; });
  const bool any_unknown = std::any_of(checks.begin(), checks.end(),
                                       [](const VerdictCheck& c) { return c.status == CheckStatus::not_evaluated; });
  return any_fail ? OverallVerdict::fail : any_unknown ? OverallVerdict::inconclusive : OverallVerdict::pass;
}

std::string format_verdict_line(const DeviceVerdict& v) {
  std::string s = v.overall == OverallVerdict::pass   ? "PASS"
                  : v.overall == OverallVerdict::fail ? "FAIL"
                                                      : "INCONCLUSIVE";
  s += "  " + v.serial;
  for (const auto& c : v.checks) {
    s += "  " + c.name + " " + to_string(c.status);
    if (c.status == CheckStatus::fail || ((c.name == "training" || c.name == "residual") && !c.detail.empty()))
      s += " (" + c.detail + ")";
  }
  return s;
}

}  // namespace ats::station

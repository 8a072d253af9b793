// run_report_verdict.cpp — stored verdict lines, plan limits, fit vs acceptance.
#include "ats/reports/run_report_verdict.hpp"

#include "ats/reports/display_units.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/run_report_model.hpp"
#include "ats/fit/units.hpp"

#include <nlohmann/json.hpp>

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ats::reports {
namespace {

std::vector<std::string> split_double_space(std::string_view s) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t p = s.find("  ", start);
    std::string part(s.substr(start, p == std::string_view::npos ? std::string_view::npos : p - start));
    if (!part.empty()) parts.push_back(part);
    if (p == std::string_view::npos) break;
    start = p + 2;
  }
  return parts;
}

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.substr(s.size() - tail.size()) == tail;
}

std::string unit_of(std::string_view key) {
  if (ends_with(key, "_c_per_min")) return "°C/min";
  if (ends_with(key, "_ug_per_c")) return "µg/°C";
  if (ends_with(key, "_ppm_per_c")) return "ppm/°C";
  if (ends_with(key, "_mg")) return "mg";
  if (ends_with(key, "_ug")) return "µg";
  if (ends_with(key, "_ppm")) return "ppm";
  if (ends_with(key, "_c")) return "°C";
  if (ends_with(key, "_s")) return "s";
  return "";
}

}  // namespace

namespace {

/// value, limit, unit and detail of one stored check document into `to` (fields missing or
/// of the wrong type are left as they were).
void merge_check(StoredCheck& to, const nlohmann::json& c) {
  if (c.contains("value") && c["value"].is_number()) to.value = c["value"].get<double>();
  if (c.contains("limit") && c["limit"].is_number()) to.limit = c["limit"].get<double>();
  if (c.contains("unit") && c["unit"].is_string()) to.unit = c["unit"].get<std::string>();
  if (c.contains("detail") && c["detail"].is_string() && !c["detail"].get<std::string>().empty())
    to.detail = c["detail"].get<std::string>();
}

/// Values, limits, units and details of the checks from the verdict document, matched by name.
void merge_detail(StoredVerdict& v, std::string_view detail_json) {
  if (detail_json.empty()) return;
  const nlohmann::json doc = nlohmann::json::parse(detail_json, nullptr, false);
  if (!doc.is_object() || !doc.contains("checks") || !doc["checks"].is_array()) return;
  for (const auto& c : doc["checks"]) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string()) continue;
    const std::string name = c["name"].get<std::string>();
    auto it = std::find_if(v.checks.begin(), v.checks.end(), [&](const StoredCheck& s) { return s.name == name; });
    if (it != v.checks.end()) merge_check(*it, c);
  }
}

std::string num(double v, int significant) { return format_number(v, significant); }

}  // namespace

std::vector<StoredCheck> stored_checks_from_json(const nlohmann::json& checks) {
  std::vector<StoredCheck> out;
  if (!checks.is_array()) return out;
  for (const auto& c : checks) {
    if (!c.is_object() || !c.contains("name") || !c["name"].is_string()) continue;
    StoredCheck s;
    s.name = c["name"].get<std::string>();
    s.status = c.contains("status") && c["status"].is_string() ? c["status"].get<std::string>() : "?";
    merge_check(s, c);
    out.push_back(std::move(s));
  }
  return out;
}

CheckDisplay display_check(const StoredCheck& c) {
  CheckDisplay d;
  if (!c.value || c.status == "not_evaluated") return d;
  const double v = *c.value;
  const bool has_limit = c.limit.has_value();
  const double lim = c.limit.value_or(0.0);
  if (c.unit == "fraction") {
    d.measured = format_fixed(v * 100.0, 1) + " %";
    if (has_limit) d.limit = "\u2265 " + format_fixed(lim * 100.0, 1) + " %";
  } else if (c.unit == "readings") {
    d.measured = format_fixed(v, 0) + (v == 1.0 ? " reading" : " readings");
    if (has_limit) d.limit = "\u2264 " + format_fixed(lim, 0);
  } else if (c.unit == "cycle") {
    d.measured = "cycle " + format_fixed(v, 0);
  } else {
    const std::string unit(fit::unit_text(c.unit));
    d.measured = num(v, 3) + " " + unit;
    if (has_limit) d.limit = "\u2264 " + num(lim, 3) + " " + unit;
  }
  return d;
}

std::optional<StoredVerdict> parse_verdict_event(std::string_view message, std::string_view detail_json) {
  constexpr std::string_view kPrefix = "verdict ";
  if (message.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  const auto parts = split_double_space(message.substr(kPrefix.size()));
  if (parts.size() < 2) return std::nullopt;
  StoredVerdict v;
  v.overall = parts[0];
  if (v.overall != "PASS" && v.overall != "FAIL" && v.overall != "INCONCLUSIVE") return std::nullopt;
  v.serial = parts[1];
  for (std::size_t i = 2; i < parts.size(); ++i) {
    const std::string& p = parts[i];
    const std::size_t sp = p.find(' ');
    StoredCheck c;
    c.name = p.substr(0, sp);
    if (sp != std::string::npos) {
      const std::string rest = p.substr(sp + 1);
      const std::size_t paren = rest.find(" (");
      c.status = rest.substr(0, paren);
      if (paren != std::string::npos && rest.back() == ')') c.detail = rest.substr(paren + 2, rest.size() - paren - 3);
    }
    v.checks.push_back(std::move(c));
  }
  merge_detail(v, detail_json);
  return v;
}

std::optional<double> PlanLimits::find(std::string_view section, std::string_view key) const {
  for (const auto& l : limits)
    if (l.section == section && l.key == key) return l.value;
  return std::nullopt;
}

PlanLimits plan_limits_from_toml(std::string_view plan_toml) {
  PlanLimits out;
  toml::table doc;
  try {
    doc = toml::parse(plan_toml, std::string_view{"plan snapshot"});
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "plan snapshot:" << e.source().begin.line << ":" << e.source().begin.column << ": "
        << e.description();
    out.error = msg.str();
    return out;
  }
  for (const char* section : {"limits", "acceptance"}) {
    const toml::table* t = doc[section].as_table();
    if (!t) continue;
    // toml::table iterates by key order; sort by source line to keep the file's order.
    std::vector<std::pair<std::size_t, PlanLimit>> found;
    for (const auto& [k, node] : *t) {
      const auto v = node.value<double>();
      if (!v) continue;
      found.push_back({node.source().begin.line,
                       PlanLimit{section, std::string(k.str()), *v, unit_of(k.str())}});
    }
    std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& f : found) out.limits.push_back(std::move(f.second));
  }
  return out;
}

std::vector<AcceptanceCheck> acceptance_checks(const fit::FitResult& fit, const PlanLimits& limits) {
  std::vector<AcceptanceCheck> out;
  auto add = [&](const char* name, const char* key, const fit::Coefficient* c, double value, const char* unit) {
    const auto limit = limits.find("acceptance", key);
    if (!limit) return;
    AcceptanceCheck a{name, std::fabs(value), *limit, unit, std::fabs(value) <= *limit, ""};
    if (c && c->status != fit::TermStatus::estimated)
      a.detail = c->name.empty() ? "not estimated by the fit (0 used)" : c->name + " not estimated by the fit (0 used)";
    out.push_back(std::move(a));
  };
  const fit::Coefficient* b0 = fit.bias.size() > 0 ? &fit.bias[0] : nullptr;
  const fit::Coefficient* b1 = fit.bias.size() > 1 ? &fit.bias[1] : nullptr;
  const fit::Coefficient* s1 = fit.sf.size() > 0 ? &fit.sf[0] : nullptr;
  constexpr double kMgPerG = 1e3, kUgPerG = 1e6, kPpm = 1e6;
  add("abs_bias", "max_abs_bias_mg", b0, b0 ? coefficient_or_zero(*b0) * kMgPerG : 0.0, "mg");
  add("bias_tc", "max_bias_tc_ug_per_c", b1, b1 ? coefficient_or_zero(*b1) * kUgPerG : 0.0, "µg/°C");
  add("sf_tc", "max_sf_tc_ppm_per_c", s1, s1 ? coefficient_or_zero(*s1) * kPpm : 0.0, "ppm/°C");
  add("residual", "max_residual_ug", nullptr, fit.residual_rms_ug, "µg");
  // Missing terms (order 0) are reported as such rather than silently passing.
  for (auto& a : out) {
    if (a.name == "bias_tc" && !b1) a.detail = "bias order 0: b1 not in the model (0 used)";
    if (a.name == "sf_tc" && !s1) a.detail = "scale-factor order 0: s1 not in the model (0 used)";
  }
  return out;
}

}  // namespace ats::reports

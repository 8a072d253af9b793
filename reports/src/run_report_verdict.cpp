// run_report_verdict.cpp — stored verdict lines, plan limits, fit vs acceptance.
#include "ats/reports/run_report_verdict.hpp"

#include "ats/reports/run_report_model.hpp"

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

std::optional<StoredVerdict> parse_verdict_event(std::string_view message) {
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

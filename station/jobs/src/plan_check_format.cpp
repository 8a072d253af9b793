// plan_check_format.cpp — text and JSON of `ats plan check` (plan_check_format.hpp).
#include "ats/station/jobs/plan_check_format.hpp"

#include "ats/input/enum_names.hpp"
#include "ats/input/number_text.hpp"
#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <map>
#include <sstream>

namespace ats::station {

namespace {
using nlohmann::json;

std::string num(double v, const char* f = "%.3g") { return input::number_text(f, v); }

std::string pad(std::string s, std::size_t w) {
  // Display width: count UTF-8 code points, not bytes.
  std::size_t cps = 0;
  for (unsigned char c : s) cps += (c & 0xC0) != 0x80;
  if (cps < w) s.append(w - cps, ' ');
  return s;
}

constexpr input::EnumNames<fit::TermStatus, 3> kTermStatus{{
    {fit::TermStatus::estimated, "estimated"},
    {fit::TermStatus::undetermined, "undetermined"},
    {fit::TermStatus::not_modelled, "not_modelled"},
}};

std::string positions_text(const std::vector<double>& p) {
  std::string s;
  for (double a : p) s += (s.empty() ? "" : " ") + num(a, "%g") + "°";
  return s.empty() ? "0°" : s;
}

json opt_num(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json group_json(const DeviceGroupCheck& g) {
  const auto& c = g.covariance;
  json coefs = json::array(), undet = json::array(), corr = json::array();
  for (const auto& t : c.terms) {
    coefs.push_back({{"name", t.name}, {"unit", t.unit}, {"status", input::name_of(kTermStatus, t.status, "not_modelled")},
                     {"nominal", t.nominal}, {"sigma", opt_num(t.sigma)}, {"error_unit", t.error_unit},
                     {"error_at_min", opt_num(t.error_at_min)}, {"error_at_max", opt_num(t.error_at_max)},
                     {"reason", t.reason.empty() ? json(nullptr) : json(t.reason)}});
    if (t.status == fit::TermStatus::undetermined) undet.push_back({{"name", t.name}, {"reason", t.reason}});
  }
  for (const auto& p : c.correlated) corr.push_back({{"a", p.a}, {"b", p.b}, {"correlation", p.correlation}});
  return {{"model", g.model},
          {"serials", g.serials},
          {"representative", g.representative},
          {"positions_deg", g.positions_deg},
          {"temperature_source", c.temperature_source},
          {"noise", {{"output_noise_ug", g.noise.output_noise_ug}, {"temp_noise_c", g.noise.temp_noise_c},
                     {"source", g.noise_source}}},
          {"n_samples", c.n_samples},
          {"temp_min_c", c.temp_min_c},
          {"temp_max_c", c.temp_max_c},
          {"bias_order", c.bias_order},
          {"sf_order", c.sf_order},
          {"condition_number", c.condition_number},
          {"coefficients", coefs},
          {"undetermined", undet},
          {"correlated", corr},
          {"residual", {{"max_ug", c.residual_max_ug}, {"rms_ug", c.residual_rms_ug},
                        {"determined", c.compensation_determined},
                        {"note", c.compensation_note.empty() ? json(nullptr) : json(c.compensation_note)},
                        {"temp_c", c.residual_temp_c}, {"sigma_ug", c.residual_sigma_ug}}}};
}

std::string fit_model_text(const fit::FitOptions& f) {
  return "fit model: bias order " + std::to_string(f.bias_order) + ", scale-factor order " + std::to_string(f.sf_order) +
         ", T_ref " + num(f.t_ref_c, "%g") + " °C, lag " + (f.lag == fit::LagMode::auto_fit ? "fitted" : "off") +
         " (without a device sensor), hysteresis " + (f.hysteresis ? "on" : "off") + ", K2/misalignment on";
}
}  // namespace

const DeviceGroupCheck& worst_group(const PlanCheckReport& r) {
  std::size_t w = 0;
  for (std::size_t i = 1; i < r.groups.size(); ++i)
    if (r.groups[i].covariance.residual_max_ug > r.groups[w].covariance.residual_max_ug) w = i;
  return r.groups.at(w);
}

nlohmann::json plan_check_to_json(const PlanCheckReport& r) {
  json groups = json::array();
  for (const auto& g : r.groups) groups.push_back(group_json(g));
  const auto& f = r.fit_options;
  return {{"plan", r.plan_path},
          {"duration_s", r.duration_s},
          {"interval_s", r.interval_s},
          {"n_devices", r.n_devices},
          {"fit_model", {{"t_ref_c", f.t_ref_c}, {"bias_order", f.bias_order}, {"sf_order", f.sf_order},
                         {"lag", f.lag == fit::LagMode::auto_fit ? "auto" : "off"}, {"hysteresis", f.hysteresis},
                         {"k2_and_misalignment", f.k2_and_misalignment}}},
          {"residual_limit_ug", opt_num(r.residual_limit_ug)},
          {"groups", groups},
          {"residual_max_ug", r.residual_max_ug},
          {"residual_rms_ug", r.residual_rms_ug},
          {"compensation_determined", r.compensation_determined},
          {"good_enough", r.good_enough},
          {"verdict", r.verdict}};
}

std::string format_plan_check(const PlanCheckReport& r) {
  std::ostringstream o;
  o << "plan " << r.plan_path << ": " << r.n_devices << " devices, a sample every " << num(r.interval_s, "%g")
    << " s, predicted duration " << thermal::format_duration_s(r.duration_s) << " (chamber model, simulated time)\n";
  o << fit_model_text(r.fit_options) << "\n";
  for (const auto& g : r.groups) {
    const auto& c = g.covariance;
    o << "\nmodel " << g.model << ", positions " << positions_text(g.positions_deg) << ", temperature "
      << c.temperature_source << " — " << g.serials.size() << " device(s): " << g.serials.front()
      << (g.serials.size() > 1 ? " … " + g.serials.back() : "") << " (nominal coefficients of " << g.representative
      << ")\n";
    o << "  noise " << num(g.noise.output_noise_ug, "%g") << " µg, temperature " << num(g.noise.temp_noise_c, "%g")
      << " °C (" << g.noise_source << "); " << c.n_samples << " readings over " << num(c.temp_min_c, "%.1f") << " … "
      << num(c.temp_max_c, "%.1f") << " °C\n";
    o << "  " << pad("coefficient", 13) << pad("unit", 15) << pad("nominal", 13) << pad("predicted σ", 14)
      << pad("at T_min", 14) << "at T_max\n";
    for (const auto& t : c.terms) {
      if (t.status != fit::TermStatus::estimated) continue;
      auto eff = [&](const std::optional<double>& e) {
        return e ? num(*e) + " " + (t.error_unit == "ug" ? "µg" : "ppm") : std::string("—");
      };
      o << "  " << pad(t.name, 13) << pad(t.unit, 15) << pad(num(t.nominal, "%.4g"), 13)
        << pad(t.sigma ? num(*t.sigma) : "—", 14) << pad(eff(t.error_at_min), 14) << eff(t.error_at_max) << "\n";
    }
    bool any = false;
    for (const auto& t : c.terms)
      if (t.status == fit::TermStatus::undetermined) {
        if (!any) o << "  undetermined by this plan:\n";
        any = true;
        o << "    " << t.name << ": " << t.reason << "\n";
      }
    std::string off;
    for (const auto& t : c.terms)
      if (t.status == fit::TermStatus::not_modelled && !t.reason.empty())
        off += (off.empty() ? "" : "; ") + t.name + " (" + t.reason + ")";
    if (!off.empty()) o << "  not modelled: " << off << "\n";
    if (!c.correlated.empty()) {
      o << "  strongly correlated (|ρ| > 0.95):";
      for (const auto& p : c.correlated) o << " " << p.a << "–" << p.b << " " << num(p.correlation, "%+.3f");
      o << "\n";
    }
    o << "  compensation residual (1σ, " << num(c.temp_min_c, "%.1f") << " … " << num(c.temp_max_c, "%.1f")
      << " °C, a_i = ±1 g): max " << num(c.residual_max_ug) << " µg, rms " << num(c.residual_rms_ug) << " µg"
      << (c.compensation_determined ? "" : " — not determined: " + c.compensation_note) << "\n";
  }
  o << "\nverdict: " << r.verdict << "\n";
  return o.str();
}

std::string format_plan_comparison(const PlanCheckReport& a, const PlanCheckReport& b) {
  const auto& ga = worst_group(a).covariance;
  const auto& gb = worst_group(b).covariance;
  std::ostringstream o;
  constexpr std::size_t kW = 26;
  auto row = [&](const std::string& label, const std::string& x, const std::string& y) {
    o << pad(label, kW) << pad(x, kW) << y << "\n";
  };
  row("", a.plan_path, b.plan_path);
  row("duration", thermal::format_duration_s(a.duration_s), thermal::format_duration_s(b.duration_s));
  row("devices", std::to_string(a.n_devices), std::to_string(b.n_devices));
  row("temperature range °C", num(ga.temp_min_c, "%.1f") + " … " + num(ga.temp_max_c, "%.1f"),
      num(gb.temp_min_c, "%.1f") + " … " + num(gb.temp_max_c, "%.1f"));
  // Every coefficient name of either plan, in the first plan's order then the second's.
  std::vector<std::string> names;
  for (const auto* g : {&ga, &gb})
    for (const auto& t : g->terms)
      if (std::find(names.begin(), names.end(), t.name) == names.end()) names.push_back(t.name);
  auto cell = [](const fit::PlanCovariance& c, const std::string& name) -> std::string {
    const fit::PredictedTerm* t = c.find(name);
    if (!t) return "not in model";
    if (t->status == fit::TermStatus::undetermined) return "undetermined";
    if (t->status == fit::TermStatus::not_modelled) return "not modelled";
    return t->sigma ? num(*t->sigma) : "—";
  };
  for (const auto& n : names) {
    const fit::PredictedTerm* t = ga.find(n) ? ga.find(n) : gb.find(n);
    row("σ " + n + " (" + t->unit + ")", cell(ga, n), cell(gb, n));
  }
  row("residual max µg", num(a.residual_max_ug), num(b.residual_max_ug));
  row("residual rms µg", num(a.residual_rms_ug), num(b.residual_rms_ug));
  row("limit µg", a.residual_limit_ug ? num(*a.residual_limit_ug) : "none",
      b.residual_limit_ug ? num(*b.residual_limit_ug) : "none");
  row("verdict", a.good_enough ? "good enough" : "not good enough", b.good_enough ? "good enough" : "not good enough");
  return o.str();
}

}  // namespace ats::station

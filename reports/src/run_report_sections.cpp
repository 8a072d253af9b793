// run_report_sections.cpp — the run report's tables: verdict (measured value and limit of
// every check), the fit against [acceptance], the plan's limits, the coefficients, events.
#include "ats/reports/display_units.hpp"
#include "run_report_parts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <set>

namespace ats::reports::detail {
namespace {

/// Column titles for the station's check names.
std::string check_title(const std::string& name) {
  if (name == "completeness") return "completeness";
  if (name == "temp_band") return "readings outside the temperature band";
  if (name == "abs_bias") return "|bias|";
  if (name == "bias_tc") return "|bias TC|";
  if (name == "sf_tc") return "|SF TC|";
  if (name == "residual") return "rms residual";
  if (name == "noise") return "noise";
  if (name == "training") return "training";
  return name;
}

std::string tone_of(const std::string& status) {
  return status == "pass" ? "pass" : status == "fail" ? "fail" : "warn";
}

/// The measured value (and its limit unless the column header has it), or the status alone
/// when the run stored no value.
std::string check_cell(const StoredCheck& c, bool limit_in_header) {
  const CheckDisplay d = display_check(c);
  if (d.measured.empty()) return c.status == "not_evaluated" ? "not evaluated" : c.status;
  return d.limit.empty() || limit_in_header ? d.measured : d.measured + " (" + d.limit + ")";
}

/// One row of a table of checks: the cells before the checks (with their tones), the name
/// the notes use, and the checks.
struct ChecksRow {
  std::vector<std::string> lead, lead_tones;
  std::string who;
  std::vector<StoredCheck> checks;
};

/// One column per check name (in first-seen order) after `lead_columns`, each cell the
/// measured value toned by its status. A check's limit heads its column when every row that
/// has it stored the same one ("|bias| ≤ 5 mg"), else it stands beside each value. Notes get
/// the detail of every check (`all_details`) or only of those that did not pass.
HtmlTable checks_table(std::string caption, std::vector<std::string> lead_columns, const std::vector<ChecksRow>& rows,
                       bool all_details, std::vector<std::string>& notes) {
  std::vector<std::string> names;
  for (const auto& r : rows)
    for (const auto& c : r.checks)
      if (std::find(names.begin(), names.end(), c.name) == names.end()) names.push_back(c.name);
  HtmlTable t;
  t.caption = std::move(caption);
  t.columns = std::move(lead_columns);
  const std::size_t lead = t.columns.size();
  std::vector<bool> in_header;
  for (const auto& n : names) {
    std::optional<std::string> limit;
    bool same = true;
    for (const auto& r : rows)
      for (const auto& c : r.checks)
        if (c.name == n) {
          const std::string l = display_check(c).limit;
          if (l.empty()) continue;  // no value stored (older run) or not evaluated: says nothing
          same = same && (!limit || *limit == l);
          limit = l;
        }
    in_header.push_back(limit && same);
    t.columns.push_back(check_title(n) + (in_header.back() ? " " + *limit : ""));
    t.numeric_columns.push_back(lead + in_header.size() - 1);
  }
  for (const auto& r : rows) {
    std::vector<std::string> row = r.lead, tones = r.lead_tones;
    for (std::size_t k = 0; k < names.size(); ++k) {
      const std::string& n = names[k];
      auto it = std::find_if(r.checks.begin(), r.checks.end(), [&](const StoredCheck& c) { return c.name == n; });
      if (it == r.checks.end()) {
        row.push_back("\u2014");
        tones.push_back("");
        continue;
      }
      row.push_back(check_cell(*it, in_header[k]));
      tones.push_back(tone_of(it->status));
      if ((all_details || it->status != "pass") && !it->detail.empty()) notes.push_back(r.who + " " + n + ": " + it->detail);
    }
    t.rows.push_back(std::move(row));
    t.cell_tones.push_back(std::move(tones));
  }
  return t;
}

void add_station_verdicts(HtmlPage& page, const std::vector<StoredVerdict>& verdicts) {
  std::vector<ChecksRow> rows;
  bool any_value = false;
  for (const auto& v : verdicts) {
    rows.push_back({{v.serial, v.overall}, {"", v.overall == "PASS" ? "pass" : v.overall == "FAIL" ? "fail" : "warn"},
                    v.serial, v.checks});
    for (const auto& c : v.checks) any_value = any_value || c.value.has_value();
  }
  std::vector<std::string> notes;
  page.add_table(checks_table("Station verdict at the end of the run: each check's measured value against its limit",
                              {"device", "verdict"}, rows, false, notes));
  if (!any_value)
    page.add_paragraph("This run stored its verdict without the measured values (recorded by an older ATS): "
                       "the table shows each check's status.");
  for (const auto& n : notes) page.add_paragraph(n);
}

void add_fit_acceptance(HtmlPage& page, const RunView& view) {
  const PlanLimits& limits = view.limits;
  if (!limits.find("acceptance", "max_abs_bias_mg") && !limits.find("acceptance", "max_residual_ug")) {
    page.add_paragraph("The plan has no [acceptance] section: no pass/fail limits apply to the fit.");
    return;
  }
  // The numbers are those the fit stored with its acceptance (residual and noise: the
  // firmware residual of the exported blob, docs/fit-json.md) — the ones the run's verdict
  // recorded; only a fit stored without an acceptance is judged here, on its own
  // coefficients and full-model residual.
  std::vector<std::string> notes;
  std::vector<ChecksRow> rows;
  for (const auto& d : view.devices) {
    if (!d.fit) continue;
    ChecksRow r;
    r.who = d.device.serial + " (fit " + std::to_string(d.fit_record->id) + ")";
    r.lead = {r.who};
    r.lead_tones = {""};
    const auto& stored = member_of(member_of(d.fit_doc, "acceptance"), "checks");
    if (stored.is_array() && !stored.empty()) {
      r.checks = stored_checks_from_json(stored);
    } else {
      notes.push_back(r.who + " was stored without its acceptance (a fit made before wave 2): judged here on "
                      "its coefficients and full-model residual rms.");
      for (const auto& a : acceptance_checks(*d.fit, limits))
        r.checks.push_back({a.name, a.pass ? "pass" : "fail", a.detail, a.value, a.limit, a.unit});
    }
    rows.push_back(std::move(r));
  }
  if (rows.empty()) return;
  page.add_table(checks_table("Stored fit against the plan's [acceptance] (residual and noise: the firmware "
                              "residual of the exported blob)",
                              {"device"}, rows, false, notes));
  for (const auto& n : notes) page.add_paragraph(n);
}

}  // namespace

const nlohmann::json& member_of(const nlohmann::json& j, const char* key) {
  static const nlohmann::json null_json;
  return j.is_object() && j.contains(key) ? j[key] : null_json;
}

std::string fit_label(const RunDeviceView& d) {
  std::string s = std::to_string(d.fit_record->id) + " (" + d.fit_record->model;
  if (d.current_fit_id && *d.current_fit_id == d.fit_record->id) s += ", current";
  else if (d.current_fit_id) s += ", not the current fit " + std::to_string(*d.current_fit_id);
  if (d.fit_record->incomplete) s += ", incomplete";
  return s + ")";
}

FirmwareResidualShown firmware_residual_shown(const nlohmann::json& doc) {
  const auto& fw = member_of(doc, "firmware_residual");
  if (!fw.is_object()) return {"not stored", "", "", "the fit was made before fits stored their firmware residual"};
  if (!fw.value("available", false)) return {"none", "", "", fw.value("reason", std::string("?"))};
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr int kDigits = 3;  // a residual in µg read against a limit of a few µg
  const auto rms_max = [&](const nlohmann::json& f) {
    return format_number(f.value("rms_ug", kNaN), kDigits) + " / " + format_number(f.value("max_abs_ug", kNaN), kDigits) +
           " µg";
  };
  FirmwareResidualShown out;
  out.rms_max = rms_max(fw);
  std::string terms;
  for (const auto& t : fw.value("terms", nlohmann::json::array()))
    if (t.is_string()) terms += (terms.empty() ? "" : ", ") + t.get<std::string>();
  const int format = fw.value("format_version", 0);
  out.format = "format " + std::to_string(format) + ": " + terms;
  // Both formats stored (the fit found τ, h or c): the one not exported by default beside it.
  const char* other = format == 2 ? "v1" : "v2";
  if (fw.contains("v1") && fw.contains("v2") && fw[other].is_object())
    out.other_format = std::string("format ") + (format == 2 ? "1" : "2") + ": " + rms_max(fw[other]);
  return out;
}

std::string firmware_residual_text(const nlohmann::json& doc) {
  const FirmwareResidualShown f = firmware_residual_shown(doc);
  if (!f.reason.empty()) return f.rms_max + ": " + f.reason;
  return f.rms_max + " (" + f.format + (f.other_format.empty() ? "" : "; " + f.other_format) + ")";
}

void add_verdict_section(HtmlPage& page, const RunView& view) {
  page.add_heading("Verdict");
  std::vector<StoredVerdict> verdicts;
  for (const auto& e : view.events)
    if (auto v = parse_verdict_event(e.message, e.detail_json)) verdicts.push_back(*v);
  if (verdicts.empty()) page.add_note("No verdict stored for this run (the run did not reach its end, or was imported).");
  else add_station_verdicts(page, verdicts);
  if (!view.limits.error.empty()) {
    page.add_note("The plan snapshot could not be read for its limits: " + view.limits.error, "fail");
    return;
  }
  add_fit_acceptance(page, view);
  std::string text;
  for (const auto& l : view.limits.limits)
    text += (text.empty() ? "" : ", ") + l.key + " = " + format_number(l.value) + (l.unit.empty() ? "" : " " + l.unit);
  page.add_paragraph(text.empty() ? "The plan snapshot has no [limits] or [acceptance] section."
                                  : "Limits of the plan as run ([limits], [acceptance]): " + text + ".");
}

void add_fit_section(HtmlPage& page, const RunView& view) {
  page.add_heading("Fit");
  std::vector<const RunDeviceView*> fitted;
  for (const auto& d : view.devices)
    if (d.fit) fitted.push_back(&d);
  if (fitted.empty()) {
    page.add_paragraph("No fit stored for this run.");
    return;
  }
  page.add_paragraph("The stored fit of each device: first what firmware delivers with the exported blob (the "
                     "firmware residual stored with the fit, through the C99 reference), then the full fitted "
                     "model's residual and its coefficients, value \u00b1 1\u03c3 in display units (µg, ppm; raw "
                     "values in g and 1/°C are in the fit's JSON, docs/fit-json.md).");
  // Rows are quantities, columns devices: four devices per table keeps it inside the page.
  constexpr std::size_t kDevicesPerTable = 4;
  for (std::size_t first = 0; first < fitted.size(); first += kDevicesPerTable) {
    const std::size_t last = std::min(fitted.size(), first + kDevicesPerTable);
    HtmlTable t;
    t.columns = {"quantity"};
    for (std::size_t k = first; k < last; ++k) t.columns.push_back(fitted[k]->device.serial);
    std::size_t max_bias = 0, max_sf = 0;
    for (std::size_t k = first; k < last; ++k) {
      max_bias = std::max(max_bias, fitted[k]->fit->bias.size());
      max_sf = std::max(max_sf, fitted[k]->fit->sf.size());
    }
    std::vector<std::string> reasons;  // why terms are undetermined / not modelled, once each
    auto row = [&](const std::string& name, auto cell) {
      std::vector<std::string> r{name};
      for (std::size_t k = first; k < last; ++k) r.push_back(cell(*fitted[k]));
      t.rows.push_back(std::move(r));
    };
    auto coef = [&](const fit::Coefficient& c) {
      if (c.status == fit::TermStatus::estimated && c.value) return coefficient_display(c);
      const std::string word = c.status == fit::TermStatus::undetermined ? "undetermined" : "not modelled";
      const std::string why = c.name + " " + word + (c.reason.empty() ? "" : ": " + c.reason);
      if (std::find(reasons.begin(), reasons.end(), why) == reasons.end()) reasons.push_back(why);
      return word;
    };
    row("fit", [](const RunDeviceView& d) { return fit_label(d); });
    bool other_format = false;
    for (std::size_t k = first; k < last; ++k)
      other_format = other_format || !firmware_residual_shown(fitted[k]->fit_doc).other_format.empty();
    row("firmware residual rms / max", [&](const RunDeviceView& d) {
      const FirmwareResidualShown f = firmware_residual_shown(d.fit_doc);
      if (!f.reason.empty()) {
        const std::string why = d.device.serial + " firmware residual " + f.rms_max + ": " + f.reason;
        if (std::find(reasons.begin(), reasons.end(), why) == reasons.end()) reasons.push_back(why);
      }
      return f.rms_max;
    });
    row("firmware blob", [](const RunDeviceView& d) {
      const std::string f = firmware_residual_shown(d.fit_doc).format;
      return f.empty() ? std::string("\u2014") : f;
    });
    if (other_format)
      row("other blob format", [](const RunDeviceView& d) {
        const std::string f = firmware_residual_shown(d.fit_doc).other_format;
        return f.empty() ? std::string("\u2014") : f;
      });
    row("full-model residual rms / max", [](const RunDeviceView& d) {
      return format_number(d.fit->residual_rms_ug, 3) + " / " + format_number(d.fit->residual_max_ug, 3) + " µg";
    });
    row("model temperature", [](const RunDeviceView& d) { return d.fit->temperature_source; });
    row("T_ref; range", [](const RunDeviceView& d) {
      return format_fixed(d.fit->t_ref_c, 1) + " °C; " + format_fixed(d.fit->temp_min_c, 1) + " \u2026 " +
             format_fixed(d.fit->temp_max_c, 1) + " °C";
    });
    row("orders n / m", [](const RunDeviceView& d) {
      return std::to_string(d.fit->bias_order) + " / " + std::to_string(d.fit->sf_order) + " (" + d.fit->order_method + ")";
    });
    for (std::size_t k = 0; k < max_bias; ++k)
      row("b" + std::to_string(k), [&, k](const RunDeviceView& d) {
        return k < d.fit->bias.size() ? coef(d.fit->bias[k]) : std::string("—");
      });
    row("K1_ref", [&](const RunDeviceView& d) {
      return d.fit->scale_factor_determined ? coef(d.fit->k1_ref)
                                            : "nominal " + format_number(d.fit->nominal_k1_used.value_or(NAN), 6) +
                                                  " (one orientation)";
    });
    for (std::size_t k = 0; k < max_sf; ++k)
      row("s" + std::to_string(k + 1), [&, k](const RunDeviceView& d) {
        return k < d.fit->sf.size() ? coef(d.fit->sf[k]) : std::string("—");
      });
    row("K2", [&](const RunDeviceView& d) { return coef(d.fit->k2); });
    row("\u03b4o / \u03b4p", [&](const RunDeviceView& d) { return coef(d.fit->delta_o) + " / " + coef(d.fit->delta_p); });
    row("lag \u03c4", [&](const RunDeviceView& d) { return coef(d.fit->tau_s); });
    row("hysteresis h", [&](const RunDeviceView& d) { return coef(d.fit->hysteresis_g); });
    t.numeric_columns.clear();
    for (std::size_t k = first; k < last; ++k) t.numeric_columns.push_back(k - first + 1);
    page.add_table(std::move(t));
    std::string text;
    for (const auto& r : reasons) text += (text.empty() ? "" : "; ") + r;
    if (!text.empty()) page.add_paragraph(text + ".");
  }
}


void add_events_section(HtmlPage& page, const RunView& view) {
  page.add_heading("Events");
  if (view.events.empty()) {
    page.add_paragraph("No events recorded.");
    return;
  }
  HtmlTable t{{"time", "kind", "message"}, {}, "", {}};
  for (const auto& e : view.events) {
    t.rows.push_back({format_run_time(e.time_s), std::string(db::to_string(e.kind)), e.message});
    t.row_tones.push_back(e.kind == db::EventKind::fault ? "fail" : e.kind == db::EventKind::warning ? "warn" : "");
  }
  page.add_table(std::move(t));
}

}  // namespace ats::reports::detail

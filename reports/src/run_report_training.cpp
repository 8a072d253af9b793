// run_report_training.cpp — thermal training in the run report: bias and scale factor at
// T_ref per cycle and device with the settling band, and the decision of every unit.
//
// Read from the run's training events (kind "training", detail {"type":"training_unit",
// serial, cycle, status, settled_at_cycle, bias_tref_ug, sf_tref_ma_per_g, bias_spread_ug,
// bias_limit_ug, sf_spread_ppm, sf_limit_ppm, last_n, …}; docs/training.md). Values are shown
// relative to each unit's mean over its last `last_n` cycles — where the rule decides:
//
//     bias_rel_ug(k)  = b(k) − mean_W(b)                     µg
//     sf_rel_ppm(k)   = (K(k) / mean_W(K) − 1) · 1e6          ppm
//
// and the band is ± the plan's spread limit about that mean.
#include "ats/reports/display_units.hpp"
#include "run_report_parts.hpp"
#include "numbers.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace ats::reports::detail {
namespace {


struct CyclePoint {
  double bias_ug = kNaN;
  double sf_ma_per_g = kNaN;
};

struct UnitTraining {
  std::map<int, CyclePoint> cycles;  // cycle → estimate
  nlohmann::json last;               // the unit's last decision document
};

double number(const nlohmann::json& j, const char* key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : kNaN;
}

std::map<std::string, UnitTraining> read_training(const std::vector<db::EventRecord>& events) {
  std::map<std::string, UnitTraining> units;
  for (const auto& e : events) {
    if (e.kind != db::EventKind::training || e.detail_json.empty()) continue;
    const nlohmann::json d = nlohmann::json::parse(e.detail_json, nullptr, false);
    if (!d.is_object() || d.value("type", std::string()) != "training_unit" || !d.contains("serial") ||
        !d["serial"].is_string() || !d.contains("cycle") || !d["cycle"].is_number_integer())
      continue;
    UnitTraining& u = units[d["serial"].get<std::string>()];
    u.cycles[d["cycle"].get<int>()] = CyclePoint{number(d, "bias_tref_ug"), number(d, "sf_tref_ma_per_g")};
    u.last = d;
  }
  return units;
}

/// Mean of the finite values of the last n cycles.
double window_mean(const std::map<int, CyclePoint>& cycles, int n, double CyclePoint::*field) {
  double sum = 0.0;
  int used = 0;
  for (auto it = cycles.rbegin(); it != cycles.rend() && used < n; ++it)
    if (std::isfinite(it->second.*field)) {
      sum += it->second.*field;
      ++used;
    }
  return used ? sum / used : kNaN;
}

}  // namespace

void add_training_section(HtmlPage& page, const RunView& view) {
  const auto units = read_training(view.events);
  if (units.empty()) return;
  page.add_heading("Thermal training");
  int max_cycle = 0, last_n = 3;
  double bias_limit = kNaN, sf_limit = kNaN;
  for (const auto& [serial, u] : units) {
    max_cycle = std::max(max_cycle, u.cycles.rbegin()->first);
    last_n = u.last.value("last_n", last_n);
    bias_limit = number(u.last, "bias_limit_ug");
    sf_limit = number(u.last, "sf_limit_ppm");
  }
  ChartSpec bc{.id = "training-bias", .title = "Bias at T_ref per cycle (about each unit's mean of its last " +
                                                   std::to_string(last_n) + " cycles)",
               .x_label = "thermal cycle (#)", .y_label = "bias \u2212 mean (µg)"};
  ChartSpec sc{.id = "training-sf", .title = "Scale factor at T_ref per cycle (about each unit's mean of its last " +
                                                 std::to_string(last_n) + " cycles)",
               .x_label = "thermal cycle (#)", .y_label = "K1/mean \u2212 1 (ppm)"};
  for (ChartSpec* c : {&bc, &sc}) {
    c->x_integer = true;
    c->half_width = true;
    c->max_points = 0;
    c->height_px = 300;
    for (int k = 1; k <= max_cycle; ++k) c->x.push_back(k);
  }
  HtmlTable t{{"device", "status", "settled at cycle", "bias spread (limit)", "SF spread (limit)", "cycles", "note"},
              {}, "Decision after the last cycle (sample standard deviation over the last " + std::to_string(last_n) +
                      " cycles)", {}};
  t.numeric_columns = {2, 5};
  for (const auto& [serial, u] : units) {
    const double bias_mean = window_mean(u.cycles, last_n, &CyclePoint::bias_ug);
    const double sf_mean = window_mean(u.cycles, last_n, &CyclePoint::sf_ma_per_g);
    ChartSeries b{.label = serial, .unit = "µg", .y = std::vector<double>(bc.x.size(), kNaN), .span_gaps = true,
                  .with_markers = true, .point_size_px = 6};
    ChartSeries s{.label = serial, .unit = "ppm", .y = std::vector<double>(sc.x.size(), kNaN), .span_gaps = true,
                  .with_markers = true, .point_size_px = 6};
    for (const auto& [k, p] : u.cycles) {
      if (k < 1 || k > max_cycle) continue;
      b.y[static_cast<std::size_t>(k - 1)] = p.bias_ug - bias_mean;
      s.y[static_cast<std::size_t>(k - 1)] = relative_ppm(p.sf_ma_per_g, sf_mean);
    }
    bc.series.push_back(std::move(b));
    sc.series.push_back(std::move(s));
    const std::string status = u.last.value("status", std::string("?"));
    const auto settled = u.last.contains("settled_at_cycle") && u.last["settled_at_cycle"].is_number_integer()
                             ? std::optional<int>(u.last["settled_at_cycle"].get<int>())
                             : std::nullopt;
    if (settled) bc.markers.push_back(ChartMarker{.x = static_cast<double>(*settled), .label = serial + " ready", .color = "#1a7f37"});
    // Init-capture, not [&]: clang 15 cannot capture a structured binding (C++20, P1091).
    auto spread = [&last = u.last](const char* value, const char* limit, const char* unit) {
      const double v = number(last, value), l = number(last, limit);
      return std::isfinite(v) ? format_number(v, 3) + " " + unit + " (\u2264 " + format_number(l, 3) + ")" : std::string("—");
    };
    t.rows.push_back({serial, status, settled ? std::to_string(*settled) : "—",
                      spread("bias_spread_ug", "bias_limit_ug", "µg"), spread("sf_spread_ppm", "sf_limit_ppm", "ppm"),
                      std::to_string(u.cycles.size()), u.last.value("reason", std::string())});
    t.row_tones.push_back(status == "settled" ? "pass" : status == "not_settled" ? "fail" : "warn");
  }
  if (std::isfinite(bias_limit))
    bc.bands.push_back(ChartBand{.from = -bias_limit, .to = bias_limit,
                                 .label = "settling band \u00b1" + format_number(bias_limit, 3) + " µg",
                                 .color = kAcceptanceBand});
  if (std::isfinite(sf_limit))
    sc.bands.push_back(ChartBand{.from = -sf_limit, .to = sf_limit,
                                 .label = "settling band \u00b1" + format_number(sf_limit, 3) + " ppm",
                                 .color = kAcceptanceBand});
  page.add_paragraph("A unit is ready when the sample standard deviation of its bias and scale factor at T_ref over "
                     "the last " + std::to_string(last_n) + " cycles is within the plan's limits (docs/training.md). "
                     "Points: each cycle's estimate about the unit's mean of its last " + std::to_string(last_n) +
                     " cycles; green band: \u00b1 the limit.");
  page.add_chart(std::move(bc));
  page.add_chart(std::move(sc));
  page.add_table(std::move(t));
}

}  // namespace ats::reports::detail

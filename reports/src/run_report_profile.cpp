// run_report_profile.cpp — the thermal profile chart: temperatures against time, the plan's
// temperature limits, and markers for what happened (segments, cycles, pauses, suspensions,
// resumes, faults, limit clips, readings beyond the DUT limits).
#include "run_report_parts.hpp"
#include "numbers.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace ats::reports::detail {
namespace {

constexpr double kSecondsPerHour = 3600.0;
constexpr const char* kSegmentColor = "#8c959f";
constexpr const char* kCycleColor = "#6f42c1";
constexpr const char* kPauseColor = "#bf8700";
constexpr const char* kClipColor = "rgba(191,135,0,0.45)";
constexpr const char* kFaultColor = "#cf222e";
constexpr const char* kResumeColor = "#1a7f37";

std::string runner_event_of(const db::EventRecord& e) {
  if (e.detail_json.empty()) return "";
  const nlohmann::json d = nlohmann::json::parse(e.detail_json, nullptr, false);
  return d.is_object() && d.contains("runner_event") && d["runner_event"].is_string()
             ? d["runner_event"].get<std::string>()
             : "";
}

/// "segment 2/7: ramp to +70.0 °C at 1.00 °C/min ('heat')" → "S2 heat" (or "S2 ramp +70.0 °C").
std::string segment_label(const std::string& message) {
  const std::string head = "segment ";
  if (message.rfind(head, 0) != 0) return "segment";
  const std::size_t slash = message.find('/'), colon = message.find(": ");
  if (slash == std::string::npos || colon == std::string::npos) return "segment";
  std::string out = "S" + message.substr(head.size(), slash - head.size());
  const std::string rest = message.substr(colon + 2);
  const std::size_t quote = rest.rfind("('");
  if (quote != std::string::npos && rest.size() >= quote + 4 && rest.compare(rest.size() - 2, 2, "')") == 0)
    return out + " " + rest.substr(quote + 2, rest.size() - quote - 4);
  out += " " + rest.substr(0, rest.find(' '));  // ramp / soak / hold
  const std::size_t degc = rest.find(" °C");
  if (degc != std::string::npos) {
    std::size_t start = rest.rfind(' ', degc - 1);
    start = start == std::string::npos ? 0 : start + 1;
    out += " " + rest.substr(start, degc + 4 - start);
  }
  return out;
}

/// The run state a state event enters: "running → suspended: …" or "paused: …" → "suspended" / "paused".
std::string state_entered(const std::string& message) {
  const std::string arrow = "\u2192 ";
  std::size_t from = message.find(arrow);
  from = from == std::string::npos ? 0 : from + arrow.size();
  const std::size_t end = message.find_first_of(": ", from);
  return message.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

ChartMarker marker(double time_s, std::string label, const char* color, bool dashed = true) {
  return ChartMarker{.x = time_s / kSecondsPerHour, .label = std::move(label), .color = color, .dashed = dashed};
}

/// Limit clips closer together than `merge_s` become one marker; only a group of several
/// is labelled ("clip ×N"): single clips are thin lines, so segment labels stay readable.
void add_clip_markers(std::vector<ChartMarker>& out, const std::vector<double>& clips_s, double merge_s) {
  for (std::size_t i = 0; i < clips_s.size();) {
    std::size_t j = i + 1;
    while (j < clips_s.size() && clips_s[j] - clips_s[j - 1] <= merge_s) ++j;
    const std::size_t n = j - i;
    out.push_back(marker(clips_s[i], n == 1 ? "" : "clip \u00d7" + std::to_string(n), kClipColor));
    i = j;
  }
}

/// First reading of every stretch of readings whose device temperature is outside the
/// plan's DUT limits (any device).
void add_excursion_markers(std::vector<ChartMarker>& out, const RunView& view) {
  const auto lo = view.limits.find("limits", "min_dut_temp_c"), hi = view.limits.find("limits", "max_dut_temp_c");
  if (!lo && !hi) return;
  std::map<double, bool> outside;  // time → any device outside
  for (const auto& d : view.devices)
    for (const auto& s : d.samples) {
      const std::optional<double> t = s.dut_temp_c ? s.dut_temp_c : s.fixture_temp_c;
      if (!t) continue;
      const bool out_now = (lo && *t < *lo) || (hi && *t > *hi);
      outside[s.time_s] = outside[s.time_s] || out_now;
    }
  bool was = false;
  for (const auto& [time_s, now] : outside) {
    if (now && !was) out.push_back(marker(time_s, "beyond DUT limit", kFaultColor, false));
    was = now;
  }
}

std::vector<ChartMarker> profile_markers(const RunView& view, double run_length_s) {
  std::vector<ChartMarker> out;
  std::vector<double> clips_s;
  bool have_segment_events = false;
  std::string state = "";
  for (const auto& e : view.events) {
    const std::string runner = runner_event_of(e);
    if (runner == "segment_start") {
      have_segment_events = true;
      out.push_back(marker(e.time_s, segment_label(e.message), kSegmentColor));
    } else if (runner == "cycle_start") {
      out.push_back(marker(e.time_s, e.message.substr(0, e.message.find(" of ")), kCycleColor, false));
    } else if (runner == "limit_clip") {
      clips_s.push_back(e.time_s);
    } else if (runner == "safe_state") {
      out.push_back(marker(e.time_s, "safe state", kFaultColor, false));
    } else if (e.kind == db::EventKind::state) {
      const std::string next = state_entered(e.message);
      if (next == "paused") out.push_back(marker(e.time_s, "pause", kPauseColor, false));
      else if (next == "suspended") out.push_back(marker(e.time_s, "suspended", kFaultColor, false));
      else if (next == "aborted") out.push_back(marker(e.time_s, "aborted", kFaultColor, false));
      else if (next == "running" && (state == "paused" || state == "suspended"))
        out.push_back(marker(e.time_s, "resume", kResumeColor, false));
      else if (next == "running" && e.message.find("continuing at sample") != std::string::npos)
        out.push_back(marker(e.time_s, "resumed run", kResumeColor, false));
      if (!next.empty()) state = next;
    }
  }
  // Runs without profile events (imported, older): segment changes from the samples.
  if (!have_segment_events && !view.devices.empty()) {
    std::optional<int> last;
    for (const auto& s : view.devices.front().samples) {
      if (!last || s.segment != *last) out.push_back(marker(s.time_s, "S" + std::to_string(s.segment + 1), kSegmentColor));
      last = s.segment;
    }
  }
  constexpr double kClipMergeFraction = 0.02;  // clips within 2 % of the run merge into one marker
  add_clip_markers(out, clips_s, std::max(60.0, kClipMergeFraction * run_length_s));
  add_excursion_markers(out, view);
  return out;
}

void add_limit_lines(ChartSpec& c, const PlanLimits& limits) {
  struct Line {
    const char* key;
    const char* text;
    const char* color;
    bool label_at_start;  // air labels left, DUT labels right: the two limits are close
  };
  for (const Line& l : {Line{"max_dut_temp_c", "max DUT", kLimitLine, false},
                        Line{"min_dut_temp_c", "min DUT", kLimitLine, false},
                        Line{"max_air_temp_c", "max air", "#bf8700", true},
                        Line{"min_air_temp_c", "min air", "#bf8700", true}}) {
    const auto v = limits.find("limits", l.key);
    if (!v) continue;
    char text[64];
    std::snprintf(text, sizeof text, "%s %+.1f °C", l.text, *v);
    c.bands.push_back(ChartBand{.axis = BandAxis::y, .from = *v, .to = *v, .label = text, .color = l.color,
                                .label_at_start = l.label_at_start});
  }
}

}  // namespace

void add_profile_section(HtmlPage& page, const RunView& view, const RunReportOptions& options) {
  page.add_heading("Thermal profile");
  // Union of chamber-log and sample times; every series has values at its own times
  // and gaps elsewhere (lines span the gaps).
  std::map<double, std::size_t> row_of;
  for (const auto& e : view.chamber_log) row_of.emplace(e.time_s, 0);
  for (const auto& d : view.devices)
    for (const auto& s : d.samples) row_of.emplace(s.time_s, 0);
  ChartSpec c;
  c.id = "profile";
  c.title = "Thermal profile";
  c.x_label = "time since start (h)";
  c.y_label = "temperature (°C)";
  c.height_px = 400;
  c.max_points = options.max_points_per_series;
  std::size_t r = 0;
  for (auto& [t, row] : row_of) {
    row = r++;
    c.x.push_back(t / kSecondsPerHour);
  }
  auto series = [&](std::string label, std::string color, bool dashed) {
    return ChartSeries{.label = std::move(label), .unit = "°C", .y = std::vector<double>(c.x.size(), kNaN),
                       .color = std::move(color), .dashed = dashed, .span_gaps = true};
  };
  ChartSeries sp = series("setpoint", "#666666", true), air = series("air", "#000000", false),
              product = series("product", "#b8860b", false);
  const bool have_log = !view.chamber_log.empty();
  for (const auto& e : view.chamber_log) {
    const std::size_t i = row_of.at(e.time_s);
    if (e.setpoint_c) sp.y[i] = *e.setpoint_c;
    if (e.air_temp_c) air.y[i] = *e.air_temp_c;
    if (e.product_temp_c) product.y[i] = *e.product_temp_c;
  }
  std::vector<ChartSeries> dev_series;
  for (const auto& d : view.devices) {
    const bool has_dut = std::any_of(d.samples.begin(), d.samples.end(), [](const db::Sample& s) { return s.dut_temp_c; });
    ChartSeries ds = series(d.device.serial + (has_dut ? " DUT" : " fixture"), "", false);
    for (const auto& s : d.samples) {
      const std::size_t i = row_of.at(s.time_s);
      if (!have_log) {  // no chamber log: setpoint and air from the samples
        sp.y[i] = s.setpoint_c;
        air.y[i] = s.air_temp_c;
        if (s.fixture_temp_c) product.y[i] = *s.fixture_temp_c;
      }
      const std::optional<double> t = has_dut ? s.dut_temp_c : s.fixture_temp_c;
      if (t) ds.y[i] = *t;
    }
    dev_series.push_back(std::move(ds));
  }
  c.series.push_back(std::move(sp));
  c.series.push_back(std::move(air));
  c.series.push_back(std::move(product));
  for (auto& s : dev_series) c.series.push_back(std::move(s));
  const double length_s = row_of.empty() ? 0.0 : row_of.rbegin()->first - row_of.begin()->first;
  c.markers = profile_markers(view, length_s);
  add_limit_lines(c, view.limits);
  std::size_t clips = 0;
  for (const auto& e : view.events) clips += runner_event_of(e) == "limit_clip" ? 1 : 0;
  page.add_paragraph("Setpoint (dashed), chamber air, product probe and each device's own temperature. "
                     "Vertical lines: segment starts (S1, S2, …), cycles, pauses, suspensions, resumes, faults and "
                     "readings beyond the DUT limits; faint amber lines: the " + std::to_string(clips) +
                     " setpoint(s) the guard limited (see Events); horizontal dashed lines: the plan's limits.");
  page.add_chart(std::move(c));
}

}  // namespace ats::reports::detail

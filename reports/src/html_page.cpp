// html_page.cpp — HtmlPage: escaped blocks, tables and uPlot charts in one document.
#include "ats/reports/html_page.hpp"

#include "ats/reports/html_assets.hpp"
#include "html_page_script.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <stdexcept>

namespace ats::reports {
namespace {

/// A chart value as the page's data holds it: null for NaN/inf (a gap in the line), rounded to
/// 10 significant digits (the page shows far fewer; it keeps the data block small), and a
/// whole number without ".0" (below 1e10, so its text is what "%.10g" prints).
nlohmann::ordered_json json_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  const double rounded = std::strtod(buf, nullptr);
  constexpr double kLargestPlainInteger = 1e10;  // "%.10g" prints whole numbers below this without an exponent
  if (rounded == std::trunc(rounded) && std::fabs(rounded) < kLargestPlainInteger)
    return static_cast<std::int64_t>(rounded);
  return rounded;
}

/// A JSON array of `to_json(item)` for each item, in order.
template <class T, class ToJson>
nlohmann::ordered_json json_array(const std::vector<T>& items, ToJson to_json) {
  auto out = nlohmann::ordered_json::array();
  for (const auto& item : items) out.push_back(to_json(item));
  return out;
}

bool valid_id(std::string_view id) {
  if (id.empty()) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
           c == '_';
  });
}

std::string anchor_for(std::string_view text, std::size_t index) {
  std::string a = "s" + std::to_string(index) + "-";
  for (const char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9')) a += c;
    else if (c >= 'A' && c <= 'Z') a += static_cast<char>(c - 'A' + 'a');
    else if (a.back() != '-') a += '-';
  }
  return a;
}

nlohmann::ordered_json marker_json(const ChartMarker& m) {
  return {{"x", json_number(m.x)}, {"label", m.label}, {"color", m.color}, {"dashed", m.dashed}};
}

nlohmann::ordered_json band_json(const ChartBand& b) {
  return {{"axis", b.axis == BandAxis::x ? "x" : "y"},
          {"from", json_number(b.from)},
          {"to", json_number(b.to)},
          {"label", b.label},
          {"color", b.color},
          {"in_range", b.in_range},
          {"label_at_start", b.label_at_start}};
}

nlohmann::ordered_json series_json(const ChartSeries& s) {
  return {{"label", s.label},
          {"unit", s.unit},
          {"color", s.color},
          {"points", s.points},
          {"dashed", s.dashed},
          {"right_axis", s.right_axis},
          {"span_gaps", s.span_gaps},
          {"with_markers", s.with_markers},
          {"point_size", json_number(s.point_size_px)},
          {"point_labels", s.point_labels}};
}

nlohmann::ordered_json chart_json(const ChartSpec& c) {
  std::vector<std::vector<double>> ys;
  ys.reserve(c.series.size());
  for (const auto& s : c.series) ys.push_back(s.y);
  const DecimatedSeries d = c.max_points == 0 ? DecimatedSeries{c.x, ys}
                                              : decimate_min_max(c.x, ys, c.max_points);
  const auto numbers = [](const std::vector<double>& v) { return json_array(v, json_number); };
  auto data = json_array(d.ys, numbers);  // x first, then one array per series
  data.insert(data.begin(), numbers(d.x));
  return {{"id", c.id},
          {"title", c.title},
          {"x_label", c.x_label},
          {"y_label", c.y_label},
          {"y2_label", c.y2_label},
          {"height_px", c.height_px},
          {"points_in", c.x.size()},
          {"x_integer", c.x_integer},
          {"markers", json_array(c.markers, marker_json)},
          {"bands", json_array(c.bands, band_json)},
          {"row_info", c.row_info},
          {"row_links", c.row_links},
          {"series", json_array(c.series, series_json)},
          {"data", std::move(data)}};
}

/// One character and the text that stands for it.
struct CharReplacement {
  char ch;
  std::string_view text;
};

/// `text` with each character found in `table` replaced by its text.
std::string replace_chars(std::string_view text, std::span<const CharReplacement> table) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char c : text) {
    const auto r = std::find_if(table.begin(), table.end(), [c](const CharReplacement& e) { return e.ch == c; });
    if (r == table.end()) out += c;
    else out += r->text;
  }
  return out;
}

constexpr CharReplacement kHtmlEscapes[] = {
    {'&', "&amp;"}, {'<', "&lt;"}, {'>', "&gt;"}, {'"', "&quot;"}, {'\'', "&#39;"}};
constexpr CharReplacement kScriptUnsafeJson[] = {{'<', "\\u003c"}, {'>', "\\u003e"}, {'&', "\\u0026"}};

/// The data block's text: compact JSON, UTF-8 kept as is (a byte that is not UTF-8 becomes
/// U+FFFD, as the browser would read it), and '<', '>', '&' written as \u003c, \u003e, \u0026
/// so that "</script" in a label cannot close the block. Those three characters can stand
/// only inside JSON strings, so replacing them in the dumped text escapes exactly the strings.
std::string script_safe_json(const nlohmann::ordered_json& j) {
  return replace_chars(j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace), kScriptUnsafeJson);
}

}  // namespace

std::string html_escape(std::string_view text) { return replace_chars(text, kHtmlEscapes); }

std::string format_number(double value, int significant_digits) {
  if (!std::isfinite(value)) return "\u2014";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(significant_digits, 1, 17), value);
  return buf;
}

HtmlPage::HtmlPage(std::string title) : title_(std::move(title)) {}

void HtmlPage::add_heading(std::string_view text, int level) {
  level = std::clamp(level, 1, 4);
  const std::string anchor = anchor_for(text, blocks_.size());
  if (level == 2) toc_.emplace_back(anchor, std::string(text));
  const std::string tag = "h" + std::to_string(level);
  blocks_.push_back({Block::Kind::html,
                     "<" + tag + " id=\"" + anchor + "\">" + html_escape(text) + "</" + tag + ">\n"});
}

void HtmlPage::add_paragraph(std::string_view text) {
  blocks_.push_back({Block::Kind::html, "<p>" + html_escape(text) + "</p>\n"});
}

void HtmlPage::add_note(std::string_view text, std::string_view tone) {
  const std::string cls = tone == "fail" ? "note fail" : "note";
  blocks_.push_back({Block::Kind::html, "<div class=\"" + cls + "\">" + html_escape(text) + "</div>\n"});
}

void HtmlPage::add_key_values(const std::vector<std::pair<std::string, std::string>>& items) {
  std::string h = "<table class=\"kv\">\n";
  for (const auto& [k, v] : items) h += "<tr><th>" + html_escape(k) + "</th><td>" + html_escape(v) + "</td></tr>\n";
  h += "</table>\n";
  blocks_.push_back({Block::Kind::html, std::move(h)});
}

void HtmlPage::add_preformatted(std::string_view summary, std::string_view text) {
  blocks_.push_back({Block::Kind::html, "<details><summary>" + html_escape(summary) + "</summary><pre>" +
                                            html_escape(text) + "</pre></details>\n"});
}

namespace {
bool known_tone(const std::string& tone) { return tone == "pass" || tone == "fail" || tone == "warn"; }
}  // namespace

void HtmlPage::add_table(HtmlTable t) {
  if (!t.row_tones.empty() && t.row_tones.size() != t.rows.size())
    throw std::invalid_argument("HtmlTable: row_tones must be empty or one per row");
  if (!t.cell_tones.empty() && t.cell_tones.size() != t.rows.size())
    throw std::invalid_argument("HtmlTable: cell_tones must be empty or one per row");
  auto numeric = [&](std::size_t col) {
    return std::find(t.numeric_columns.begin(), t.numeric_columns.end(), col) != t.numeric_columns.end();
  };
  std::string h = "<table>\n";
  if (!t.caption.empty()) h += "<caption>" + html_escape(t.caption) + "</caption>\n";
  h += "<thead><tr>";
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    h += (numeric(c) ? "<th class=\"num\">" : "<th>") + html_escape(t.columns[c]) + "</th>";
  h += "</tr></thead>\n<tbody>\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const auto& row = t.rows[r];
    if (row.size() != t.columns.size())
      throw std::invalid_argument("HtmlTable: row " + std::to_string(r) + " has " + std::to_string(row.size()) +
                                  " cells, expected " + std::to_string(t.columns.size()));
    const std::string tone = t.row_tones.empty() ? "" : t.row_tones[r];
    h += known_tone(tone) ? "<tr class=\"" + tone + "\">" : "<tr>";
    if (!t.cell_tones.empty() && t.cell_tones[r].size() != row.size())
      throw std::invalid_argument("HtmlTable: cell_tones of row " + std::to_string(r) + " must have one entry per cell");
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::string cls = numeric(c) ? "num" : "";
      if (!t.cell_tones.empty() && known_tone(t.cell_tones[r][c])) cls += (cls.empty() ? "" : " ") + t.cell_tones[r][c];
      h += (cls.empty() ? "<td>" : "<td class=\"" + cls + "\">") + html_escape(row[c]) + "</td>";
    }
    h += "</tr>\n";
  }
  h += "</tbody>\n</table>\n";
  blocks_.push_back({Block::Kind::html, std::move(h)});
}

void HtmlPage::add_chart(ChartSpec chart) {
  if (!valid_id(chart.id)) throw std::invalid_argument("ChartSpec: id '" + chart.id + "' must be [A-Za-z0-9_-]+");
  for (const auto& c : charts_list_)
    if (c.id == chart.id) throw std::invalid_argument("ChartSpec: id '" + chart.id + "' used twice");
  for (const auto& s : chart.series)
    if (s.y.size() != chart.x.size())
      throw std::invalid_argument("ChartSpec '" + chart.id + "': series '" + s.label + "' has " +
                                  std::to_string(s.y.size()) + " values for " + std::to_string(chart.x.size()) +
                                  " x values");
  const bool decimated = chart.max_points != 0 && chart.x.size() > chart.max_points;
  auto per_row = [&](const std::vector<std::string>& v, const std::string& what) {
    if (v.empty()) return;
    if (v.size() != chart.x.size())
      throw std::invalid_argument("ChartSpec '" + chart.id + "': " + what + " has " + std::to_string(v.size()) +
                                  " entries for " + std::to_string(chart.x.size()) + " x values");
    if (decimated)
      throw std::invalid_argument("ChartSpec '" + chart.id + "': " + what + " on a chart that is decimated");
  };
  for (const auto& s : chart.series) per_row(s.point_labels, "point_labels of '" + s.label + "'");
  per_row(chart.row_info, "row_info");
  per_row(chart.row_links, "row_links");
  if (chart.x.empty()) {  // nothing to draw: say so instead of an empty canvas
    add_note("No data for the chart \u201c" + chart.title + "\u201d.");
    return;
  }
  blocks_.push_back({Block::Kind::chart, "", charts_list_.size()});
  charts_list_.push_back(std::move(chart));
  ++charts_;
}

std::string HtmlPage::render() const {
  std::string out;
  out.reserve(64 * 1024);
  out += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  out += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  out += "<title>" + html_escape(title_) + "</title>\n";
  out += "<style>\n";
  out += uplot_css();
  out += detail::page_css();
  out += "</style>\n<script>";
  out += detail::page_error_script();
  out += "</script>\n<script>\n";
  out += uplot_js();
  out += "\n</script>\n</head>\n<body>\n<main>\n";
  out += "<div id=\"ats-status\" data-charts-expected=\"" + std::to_string(charts_) +
         "\" data-charts-rendered=\"0\" data-charts-failed=\"\" data-errors=\"\" data-chart-info=\"[]\" "
         "data-overflow-px=\"0\"></div>\n";
  out += "<h1>" + html_escape(title_) + "</h1>\n";
  if (toc_.size() > 1) {
    out += "<nav><ul>\n";
    for (const auto& [anchor, text] : toc_) out += "<li><a href=\"#" + anchor + "\">" + html_escape(text) + "</a></li>\n";
    out += "</ul></nav>\n";
  }
  auto half = [&](std::size_t k) {
    return k < blocks_.size() && blocks_[k].kind == Block::Kind::chart && charts_list_[blocks_[k].chart].half_width;
  };
  bool in_row = false;  // inside a <div class="chart-row"> holding two half-width charts
  for (std::size_t k = 0; k < blocks_.size(); ++k) {
    const Block& b = blocks_[k];
    if (b.kind == Block::Kind::html) {
      out += b.html;
      continue;
    }
    const ChartSpec& c = charts_list_[b.chart];
    const bool opens_row = !in_row && half(k) && half(k + 1);
    if (opens_row) out += "<div class=\"chart-row\">\n";
    out += "<div class=\"chart\" id=\"chart-" + c.id + "\"><div class=\"tools\"><button type=\"button\" "
           "class=\"reset\">reset zoom</button>drag to zoom, double-click to reset";
    if (!c.row_info.empty()) out += " \u00b7 hover for details, click to pin";
    if (c.max_points != 0 && c.x.size() > c.max_points)
      out += " \u00b7 " + std::to_string(c.x.size()) + " points shown as min/max of " +
             std::to_string(c.max_points / 2) + " buckets";
    out += "</div><div class=\"plot\"></div>";
    if (!c.row_info.empty()) out += "<div class=\"hover\">\u00a0</div>";
    out += "</div>\n";
    if (in_row) {
      out += "</div>\n";
      in_row = false;
    } else if (opens_row) {
      in_row = true;
    }
  }
  out += "<footer>Generated by ATS. Charts: uPlot " + html_escape(uplot_version()) +
         " (MIT), embedded; this file needs no network.</footer>\n";
  out += "</main>\n<script type=\"application/json\" id=\"ats-chart-data\">";
  auto charts = nlohmann::ordered_json::array();
  for (const auto& c : charts_list_) charts.push_back(chart_json(c));
  out += script_safe_json(charts);
  out += "</script>\n<script>";
  out += detail::page_chart_script();
  out += "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace ats::reports

// html_page.cpp — HtmlPage: escaped blocks, tables and uPlot charts in one document.
#include "ats/reports/html_page.hpp"

#include "ats/reports/html_assets.hpp"
#include "html_page_script.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ats::reports {
namespace {

/// JSON string literal for text (UTF-8 kept as is; control characters escaped; '<'
/// escaped so "</script" cannot close the data block).
void append_json_string(std::string& out, std::string_view s) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
}

void append_json_number(std::string& out, double v) {
  if (!std::isfinite(v)) {
    out += "null";
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  out += buf;
}

void append_json_array(std::string& out, const std::vector<double>& values) {
  out += '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    append_json_number(out, values[i]);
  }
  out += ']';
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

void append_json_strings(std::string& out, const std::vector<std::string>& values) {
  out += '[';
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) out += ',';
    append_json_string(out, values[i]);
  }
  out += ']';
}

void append_marker_json(std::string& out, const ChartMarker& m) {
  out += "{\"x\":";
  append_json_number(out, m.x);
  out += ",\"label\":";
  append_json_string(out, m.label);
  out += ",\"color\":";
  append_json_string(out, m.color);
  out += std::string(",\"dashed\":") + (m.dashed ? "true" : "false") + "}";
}

void append_band_json(std::string& out, const ChartBand& b) {
  out += std::string("{\"axis\":\"") + (b.axis == BandAxis::x ? "x" : "y") + "\",\"from\":";
  append_json_number(out, b.from);
  out += ",\"to\":";
  append_json_number(out, b.to);
  out += ",\"label\":";
  append_json_string(out, b.label);
  out += ",\"color\":";
  append_json_string(out, b.color);
  out += std::string(",\"in_range\":") + (b.in_range ? "true" : "false");
  out += std::string(",\"label_at_start\":") + (b.label_at_start ? "true" : "false") + "}";
}

void append_chart_json(std::string& out, const ChartSpec& c) {
  std::vector<std::vector<double>> ys;
  ys.reserve(c.series.size());
  for (const auto& s : c.series) ys.push_back(s.y);
  const DecimatedSeries d = c.max_points == 0 ? DecimatedSeries{c.x, ys}
                                              : decimate_min_max(c.x, ys, c.max_points);
  out += "{\"id\":";
  append_json_string(out, c.id);
  out += ",\"title\":";
  append_json_string(out, c.title);
  out += ",\"x_label\":";
  append_json_string(out, c.x_label);
  out += ",\"y_label\":";
  append_json_string(out, c.y_label);
  out += ",\"y2_label\":";
  append_json_string(out, c.y2_label);
  out += ",\"height_px\":" + std::to_string(c.height_px);
  out += ",\"points_in\":" + std::to_string(c.x.size());
  out += std::string(",\"x_integer\":") + (c.x_integer ? "true" : "false");
  out += ",\"markers\":[";
  for (std::size_t i = 0; i < c.markers.size(); ++i) {
    if (i) out += ',';
    append_marker_json(out, c.markers[i]);
  }
  out += "],\"bands\":[";
  for (std::size_t i = 0; i < c.bands.size(); ++i) {
    if (i) out += ',';
    append_band_json(out, c.bands[i]);
  }
  out += "],\"row_info\":";
  append_json_strings(out, c.row_info);
  out += ",\"row_links\":";
  append_json_strings(out, c.row_links);
  out += ",\"series\":[";
  for (std::size_t i = 0; i < c.series.size(); ++i) {
    const auto& s = c.series[i];
    if (i) out += ',';
    out += "{\"label\":";
    append_json_string(out, s.label);
    out += ",\"unit\":";
    append_json_string(out, s.unit);
    out += ",\"color\":";
    append_json_string(out, s.color);
    out += std::string(",\"points\":") + (s.points ? "true" : "false");
    out += std::string(",\"dashed\":") + (s.dashed ? "true" : "false");
    out += std::string(",\"right_axis\":") + (s.right_axis ? "true" : "false");
    out += std::string(",\"span_gaps\":") + (s.span_gaps ? "true" : "false");
    out += std::string(",\"with_markers\":") + (s.with_markers ? "true" : "false");
    out += ",\"point_size\":";
    append_json_number(out, s.point_size_px);
    out += ",\"point_labels\":";
    append_json_strings(out, s.point_labels);
    out += '}';
  }
  out += "],\"data\":[";
  append_json_array(out, d.x);
  for (const auto& y : d.ys) {
    out += ',';
    append_json_array(out, y);
  }
  out += "]}";
}

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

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
  out += "</main>\n<script type=\"application/json\" id=\"ats-chart-data\">[";
  for (std::size_t i = 0; i < charts_list_.size(); ++i) {
    if (i) out += ',';
    append_chart_json(out, charts_list_[i]);
  }
  out += "]</script>\n<script>";
  out += detail::page_chart_script();
  out += "</script>\n</body>\n</html>\n";
  return out;
}

}  // namespace ats::reports

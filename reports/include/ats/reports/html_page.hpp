// html_page.hpp — one self-contained, offline HTML page: headings, text, tables, charts.
//
//   HtmlPage page{"Run 12 — ST-1"};
//   page.add_heading("Thermal profile");
//   page.add_paragraph("Setpoint, air and product temperature against time.");
//   page.add_table(HtmlTable{{"device", "verdict"}, {{"SN-1", "PASS"}}});
//   ChartSpec c{.id = "profile", .title = "Thermal profile", .x_label = "time since start (h)",
//               .y_label = "temperature (°C)"};
//   c.x = time_h;
//   c.series.push_back(ChartSeries{.label = "air", .unit = "°C", .y = air_c});
//   c.markers.push_back(ChartMarker{.x = 1.5, .label = "pause"});
//   c.bands.push_back(ChartBand{.axis = BandAxis::y, .from = 72, .to = 72, .label = "max DUT +72 °C"});
//   page.add_chart(std::move(c));
//   std::string html = page.render();
//
// What render() produces:
//  * every text given (title, headings, paragraphs, cells, labels) is HTML-escaped —
//    text from the database can never inject markup or script;
//  * uPlot's JS and CSS are inlined (html_assets.hpp); no URL is fetched, so the file
//    opens without a network (no src= or href= to http:// or https://);
//  * chart data is JSON inside <script type="application/json"> ("</" written as
//    "<\/"); numbers with 10 significant digits; NaN / ±inf become null (a gap);
//  * charts: axes with their labels (units), a legend with the value under the cursor,
//    drag-select to zoom (x), double-click or the "reset zoom" button to show all again;
//    shaded bands and reference lines (ChartBand) under the data, vertical event markers
//    (ChartMarker) and point labels (ChartSeries::point_labels) over it; an optional hover
//    line per x row (ChartSpec::row_info / row_links, click the plot to pin it);
//  * series longer than ChartSpec::max_points are decimated before embedding
//    (decimate_min_max below), so an hours-long run stays light and keeps its peaks;
//  * a print stylesheet: A4 portrait, charts re-drawn at the printed width, tables
//    wrapped, no zoom buttons; on screen nothing is wider than the window (≥ 1280 px);
//  * a status element <div id="ats-status" data-charts-expected="N"
//    data-charts-rendered="K" data-charts-failed="…" data-errors="…" data-chart-info="[…]"
//    data-overflow-px="W"> updated by the page's own script: K counts charts whose
//    canvas has a non-zero size and whose plot area changed when the series were drawn;
//    data-errors collects window.onerror and console.error text; data-chart-info holds,
//    per chart, {id, points (non-null values drawn), x_label, y_label, y2_label, bands,
//    markers, labels (how many of each were drawn inside the plot area)}; data-overflow-px
//    is how far the page is wider than the window. Tests read it
//    (tests/python/chromium_page.py).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace ats::reports {

/// Escape & < > " ' for HTML text and attribute values.
std::string html_escape(std::string_view text);

/// Number for a table cell: printf "%.<digits>g"; NaN / inf give "—".
std::string format_number(double value, int significant_digits = 6);

/// One y series of a chart; y[i] belongs to ChartSpec::x[i] (NaN = no value there).
struct ChartSeries {
  std::string label{};        ///< legend text
  std::string unit{};         ///< shown after the value in the legend, e.g. "°C"
  std::vector<double> y{};    ///< same length as ChartSpec::x (add_chart throws otherwise)
  std::string color{};        ///< CSS colour; empty = next colour of the built-in palette
  bool points = false;        ///< true: markers only (scatter), false: a line
  bool dashed = false;        ///< dashed line (model curves, limits)
  bool right_axis = false;    ///< plot against the right axis (ChartSpec::y2_label)
  bool span_gaps = false;     ///< draw lines across NaN gaps
  bool with_markers = false;  ///< a line with a marker at every value (points = false)
  double point_size_px = 3.0; ///< marker diameter (points or with_markers)
  /// Optional text drawn beside each point (empty string = none); empty vector = no labels,
  /// else one entry per x (add_chart throws otherwise). Only for charts that are not
  /// decimated (ChartSpec::max_points = 0 or x.size() <= max_points).
  std::vector<std::string> point_labels{};
};

/// A vertical line at x over the whole plot height, with a short label at the top
/// (segment starts, cycles, pauses, suspensions, resumes, limit excursions).
struct ChartMarker {
  double x = 0.0;
  std::string label{};
  std::string color{};        ///< CSS colour; empty = grey
  bool dashed = true;
};

enum class BandAxis { x, y };

/// A shaded range of x (e.g. the baseline runs) or of y (e.g. an acceptance band, the
/// 1σ/2σ zones), drawn under the data; from == to draws a reference line instead.
struct ChartBand {
  BandAxis axis = BandAxis::y;
  double from = 0.0;
  double to = 0.0;
  std::string label{};        ///< drawn inside the plot at the band's right (y) or top (x) edge
  std::string color{};        ///< CSS colour (use an alpha, e.g. "rgba(44,160,44,0.12)"); empty = light grey
  bool in_range = true;       ///< y bands: the y axis range includes the band
  bool label_at_start = false;  ///< y bands: label at the left end instead of the right
};

/// One chart. x must be non-decreasing (sort scatter data by x first).
struct ChartSpec {
  std::string id{};           ///< unique in the page; letters, digits, '-', '_' (add_chart throws otherwise)
  std::string title{};
  std::string x_label{};      ///< with unit, e.g. "time since start (h)"
  std::string y_label{};      ///< left axis, with unit
  std::string y2_label{};     ///< right axis; empty = no right axis
  std::vector<double> x{};
  std::vector<ChartSeries> series{};
  int height_px = 320;
  /// Largest number of points embedded per series; longer data is decimated
  /// (decimate_min_max). 0 = never decimate.
  std::size_t max_points = 4000;
  bool x_integer = false;     ///< x ticks at whole numbers only (run numbers, cycles)
  bool half_width = false;    ///< two consecutive half-width charts share a row (one column below 900 px)
  std::vector<ChartMarker> markers{};
  std::vector<ChartBand> bands{};
  /// Optional hover text per x row ("run 38 · 2026-02-25 · TST-3"), and an optional
  /// relative link per row (a file name such as "run-38.html"; only [A-Za-z0-9._/-]
  /// characters are followed). Empty = none; else one entry per x (add_chart throws
  /// otherwise). Like point_labels, only for charts that are not decimated.
  std::vector<std::string> row_info{};
  std::vector<std::string> row_links{};
};

/// A table of escaped text. Every row must have columns.size() cells (add_table throws otherwise).
struct HtmlTable {
  std::vector<std::string> columns{};
  std::vector<std::vector<std::string>> rows{};
  std::string caption{};               ///< optional, shown above the table
  /// Optional tone per row: "" plain, "pass" (green), "fail" (red), "warn" (amber).
  /// Empty vector = all plain; otherwise one entry per row.
  std::vector<std::string> row_tones{};
  /// Optional tone per cell (same words), overriding the row's; empty = none, else one
  /// vector per row with one entry per column.
  std::vector<std::vector<std::string>> cell_tones{};
  /// Columns (0-based) whose cells are numbers: right-aligned, tabular digits.
  std::vector<std::size_t> numeric_columns{};
};

/// Min/max decimation for aligned series (one x, many y).
/// x is cut into buckets of consecutive indices, B = max_points / 2 of them; each bucket
/// becomes two rows at the bucket's first and last x, and for every series the rows
/// carry that series' min and max in the bucket in the order they occurred (a series
/// with no value in the bucket gets NaN). So every peak and trough survives and the
/// result has at most max_points rows. Data with x.size() <= max_points, or
/// max_points < 4, is returned unchanged.
struct DecimatedSeries {
  std::vector<double> x;
  std::vector<std::vector<double>> ys;
};
DecimatedSeries decimate_min_max(const std::vector<double>& x,
                                 const std::vector<std::vector<double>>& ys,
                                 std::size_t max_points);

class HtmlPage {
 public:
  explicit HtmlPage(std::string title);

  /// <h1>…<h4> (level clamped to 1..4) with an anchor; level 2 entries form the contents list.
  void add_heading(std::string_view text, int level = 2);
  /// A paragraph of escaped text.
  void add_paragraph(std::string_view text);
  /// A highlighted box (e.g. "no fit stored for this run"); tone "", "warn" or "fail".
  void add_note(std::string_view text, std::string_view tone = "warn");
  /// Two-column table of name → value.
  void add_key_values(const std::vector<std::pair<std::string, std::string>>& items);
  /// Pre-formatted escaped text (plan snapshot, JSON) in a collapsible block.
  void add_preformatted(std::string_view summary, std::string_view text);
  /// Throws std::invalid_argument (programmer error) when a row's cell count differs
  /// from columns.size() or row_tones has the wrong size.
  void add_table(HtmlTable table);
  /// Throws std::invalid_argument (programmer error) for a bad or repeated id, a series,
  /// point_labels, row_info or row_links whose length differs from x, or labels / row
  /// info on a chart that would be decimated. A chart with no x values becomes a note
  /// "No data …".
  void add_chart(ChartSpec chart);

  std::size_t chart_count() const { return charts_; }
  /// The whole document (never throws for content: add_* already checked it).
  std::string render() const;

 private:
  struct Block {
    enum class Kind { html, chart } kind;
    std::string html;      // escaped markup for Kind::html
    std::size_t chart = 0; // index into charts_list_
  };
  std::string title_;
  std::vector<Block> blocks_;
  std::vector<ChartSpec> charts_list_;
  std::vector<std::pair<std::string, std::string>> toc_;  // anchor, text
  std::size_t charts_ = 0;
};

}  // namespace ats::reports

// html_page_test.cpp — HtmlPage: escaping, inlined assets, no external URLs, chart data,
// decimation.
#include "ats/reports/html_assets.hpp"
#include "ats/reports/html_page.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <stdexcept>
#include <string>

namespace ats::reports {
namespace {

std::size_t count_of(const std::string& hay, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = hay.find(needle); p != std::string::npos; p = hay.find(needle, p + needle.size())) ++n;
  return n;
}

ChartSpec small_chart(const std::string& id) {
  ChartSpec c;
  c.id = id;
  c.title = "Profile";
  c.x_label = "time since start (h)";
  c.y_label = "temperature (°C)";
  c.x = {0.0, 0.5, 1.0};
  c.series.push_back(ChartSeries{.label = "air", .unit = "°C", .y = {20.0, 45.5, 70.0}});
  return c;
}

TEST(HtmlEscape, EscapesEveryMarkupCharacter) {
  EXPECT_EQ(html_escape("<a href=\"x\">Tom & Jerry's</a>"),
            "&lt;a href=&quot;x&quot;&gt;Tom &amp; Jerry&#39;s&lt;/a&gt;");
  EXPECT_EQ(html_escape("plain °C text"), "plain °C text");
}

TEST(HtmlPage, TextFromTheDatabaseCannotInjectMarkup) {
  // GIVEN an operator name, a table cell and a chart label holding script
  HtmlPage page{"Run <script>alert(1)</script>"};
  page.add_heading("<img src=x onerror=alert(2)>");
  page.add_paragraph("operator: </p><script>alert(3)</script>");
  page.add_table(HtmlTable{{"serial"}, {{"<b>SN-1</b>"}}});
  ChartSpec c = small_chart("c1");
  c.title = "</script><script>alert(4)</script>";
  page.add_chart(c);
  // WHEN rendered
  const std::string html = page.render();
  // THEN none of it appears as markup: the only <script> tags are the page's own four
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_NE(html.find("&lt;b&gt;SN-1&lt;/b&gt;"), std::string::npos);
  EXPECT_NE(html.find("\\u003c/script\\u003e\\u003cscript\\u003ealert(4)"), std::string::npos);
  constexpr std::size_t kPageScripts = 4;  // error handler, uPlot, chart data, chart builder
  EXPECT_EQ(count_of(html, "<script"), kPageScripts);
  EXPECT_EQ(count_of(html, "</script>"), kPageScripts);
}

TEST(HtmlPage, InlinesTheChartingLibraryAndItsStyles) {
  HtmlPage page{"t"};
  page.add_chart(small_chart("c1"));
  const std::string html = page.render();
  ASSERT_GT(uplot_js().size(), 10'000u);  // the minified library is ~50 KB
  EXPECT_NE(html.find(uplot_js()), std::string::npos);
  EXPECT_NE(html.find(uplot_css()), std::string::npos);
  EXPECT_NE(html.find("new uPlot("), std::string::npos);
  EXPECT_EQ(uplot_version(), "1.6.32");
}

TEST(HtmlPage, LoadsNothingFromTheNetwork) {
  HtmlPage page{"t"};
  page.add_heading("Section");
  page.add_chart(small_chart("c1"));
  page.add_table(HtmlTable{{"a"}, {{"https://example.com/in-a-cell-is-text"}}});
  const std::string html = page.render();
  // No src/href/url()/@import pointing at a network location (a URL inside a comment or
  // escaped text is fine: it is never fetched).
  const std::regex external(R"((src|href)\s*=\s*["']?\s*(https?:)?//|url\(\s*["']?\s*(https?:)?//|@import)",
                            std::regex::icase);
  EXPECT_FALSE(std::regex_search(html, external));
  EXPECT_EQ(count_of(html, "src=\"http"), 0u);
  EXPECT_EQ(count_of(html, "href=\"http"), 0u);
}

TEST(HtmlPage, EmbedsChartDataAsJsonWithGapsForNaN) {
  HtmlPage page{"t"};
  ChartSpec c = small_chart("profile");
  c.series.push_back(ChartSeries{.label = "product", .y = {19.0, NAN, 68.25}});
  page.add_chart(c);
  const std::string html = page.render();
  EXPECT_NE(html.find("\"data\":[[0,0.5,1],[20,45.5,70],[19,null,68.25]]"), std::string::npos);
  EXPECT_NE(html.find("id=\"chart-profile\""), std::string::npos);
  EXPECT_NE(html.find("data-charts-expected=\"1\""), std::string::npos);
  EXPECT_EQ(page.chart_count(), 1u);
}

TEST(HtmlPage, ChartWithoutDataBecomesANoteNotAnEmptyCanvas) {
  HtmlPage page{"t"};
  ChartSpec c = small_chart("empty");
  c.x.clear();
  c.series.clear();
  page.add_chart(c);
  EXPECT_EQ(page.chart_count(), 0u);
  EXPECT_NE(page.render().find("No data for the chart"), std::string::npos);
}

TEST(HtmlPage, RefusesMalformedChartsAndTables) {
  HtmlPage page{"t"};
  ChartSpec bad_id = small_chart("has space");
  EXPECT_THROW(page.add_chart(bad_id), std::invalid_argument);
  ChartSpec bad_len = small_chart("c2");
  bad_len.series[0].y.pop_back();
  EXPECT_THROW(page.add_chart(bad_len), std::invalid_argument);
  page.add_chart(small_chart("c3"));
  EXPECT_THROW(page.add_chart(small_chart("c3")), std::invalid_argument);
  EXPECT_THROW(page.add_table(HtmlTable{{"a", "b"}, {{"only one"}}}), std::invalid_argument);
}

TEST(HtmlPage, EmbedsMarkersBandsPointLabelsAndHoverRowsForThePageScript) {
  HtmlPage page{"t"};
  ChartSpec c = small_chart("trend");
  c.x_integer = true;
  c.markers.push_back(ChartMarker{.x = 0.5, .label = "pause <now>"});
  c.bands.push_back(ChartBand{.axis = BandAxis::x, .from = 0.0, .to = 0.5, .label = "baseline"});
  c.bands.push_back(ChartBand{.from = -1.0, .to = 1.0, .label = "\u00b11\u03c3", .color = "rgba(0,0,0,0.1)"});
  c.series[0].point_labels = {"", "R1", ""};
  c.row_info = {"run 1", "run 2", "run 3"};
  c.row_links = {"run-1.html", "run-2.html", "run-3.html"};
  page.add_chart(c);
  const std::string html = page.render();
  EXPECT_NE(html.find("\"markers\":[{\"x\":0.5,\"label\":\"pause \\u003cnow\\u003e\",\"color\":\"\",\"dashed\":true}]"),
            std::string::npos);
  EXPECT_NE(html.find("{\"axis\":\"x\",\"from\":0,\"to\":0.5,\"label\":\"baseline\""), std::string::npos);
  EXPECT_NE(html.find("\"point_labels\":[\"\",\"R1\",\"\"]"), std::string::npos);
  EXPECT_NE(html.find("\"row_links\":[\"run-1.html\",\"run-2.html\",\"run-3.html\"]"), std::string::npos);
  EXPECT_NE(html.find("\"x_integer\":true"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"hover\">"), std::string::npos);  // the hover line under the chart
}

TEST(HtmlPage, RefusesPerRowTextOfTheWrongLengthOrOnADecimatedChart) {
  HtmlPage page{"t"};
  ChartSpec labels = small_chart("c1");
  labels.series[0].point_labels = {"R1"};
  EXPECT_THROW(page.add_chart(labels), std::invalid_argument);
  ChartSpec info = small_chart("c2");
  info.row_info = {"a", "b"};
  EXPECT_THROW(page.add_chart(info), std::invalid_argument);
  ChartSpec decimated = small_chart("c3");
  decimated.max_points = 2;  // 3 points > 2: decimated, so rows no longer match
  decimated.row_info = {"a", "b", "c"};
  EXPECT_THROW(page.add_chart(decimated), std::invalid_argument);
}

TEST(HtmlPage, TwoHalfWidthChartsShareARow) {
  HtmlPage page{"t"};
  for (const char* id : {"a", "b", "c"}) {
    ChartSpec c = small_chart(id);
    c.half_width = true;
    page.add_chart(c);
  }
  const std::string html = page.render();
  // a and b in one row; c, alone, outside any row
  const auto row = html.find("<div class=\"chart-row\">");
  ASSERT_NE(row, std::string::npos);
  EXPECT_LT(row, html.find("id=\"chart-a\""));
  EXPECT_EQ(count_of(html, "<div class=\"chart-row\">"), 1u);
  EXPECT_LT(html.find("</div>\n</div>\n", html.find("id=\"chart-b\"")), html.find("id=\"chart-c\""));
}

TEST(HtmlPage, TablesTakeCellTonesAndRightAlignedNumericColumns) {
  HtmlPage page{"t"};
  HtmlTable t{{"device", "bias"}, {{"SN-1", "1.02 mg"}}, "", {}};
  t.cell_tones = {{"", "fail"}};
  t.numeric_columns = {1};
  page.add_table(t);
  EXPECT_NE(page.render().find("<tr><td>SN-1</td><td class=\"num fail\">1.02 mg</td></tr>"), std::string::npos);
  HtmlTable bad{{"a", "b"}, {{"1", "2"}}, "", {}};
  bad.cell_tones = {{"pass"}};
  EXPECT_THROW(page.add_table(bad), std::invalid_argument);
}

TEST(HtmlPage, PrintsOnA4WithoutZoomButtonsAndWithWrappedTables) {
  HtmlPage page{"t"};
  page.add_chart(small_chart("c1"));
  const std::string html = page.render();
  EXPECT_NE(html.find("@page{size:A4 portrait"), std::string::npos);
  EXPECT_NE(html.find("@media print{"), std::string::npos);
  EXPECT_NE(html.find("overflow-wrap:anywhere"), std::string::npos);
  EXPECT_NE(html.find("addEventListener(\"beforeprint\""), std::string::npos);  // charts re-drawn at print width
}

TEST(DecimateMinMax, KeepsEveryPeakAndStaysWithinTheBudget) {
  // GIVEN 100 000 points of a slow sine with one narrow spike and one narrow dip
  constexpr std::size_t kN = 100'000, kBudget = 2'000;
  std::vector<double> x(kN), y(kN);
  for (std::size_t i = 0; i < kN; ++i) {
    x[i] = static_cast<double>(i);
    y[i] = std::sin(static_cast<double>(i) * 1e-4);
  }
  y[12'345] = 50.0;
  y[87'654] = -50.0;
  // WHEN decimated
  const auto d = decimate_min_max(x, {y}, kBudget);
  // THEN at most the budget, x still non-decreasing, and both extremes survive exactly
  ASSERT_LE(d.x.size(), kBudget);
  ASSERT_EQ(d.ys.at(0).size(), d.x.size());
  EXPECT_TRUE(std::is_sorted(d.x.begin(), d.x.end()));
  EXPECT_EQ(*std::max_element(d.ys[0].begin(), d.ys[0].end()), 50.0);
  EXPECT_EQ(*std::min_element(d.ys[0].begin(), d.ys[0].end()), -50.0);
  EXPECT_EQ(d.x.front(), 0.0);
  EXPECT_EQ(d.x.back(), static_cast<double>(kN - 1));
}

TEST(DecimateMinMax, LeavesShortSeriesUntouchedAndGapsAsGaps) {
  const std::vector<double> x{0, 1, 2};
  const auto same = decimate_min_max(x, {{1, 2, 3}}, 4000);
  EXPECT_EQ(same.x, x);
  std::vector<double> xs(100), all_nan(100, NAN);
  for (int i = 0; i < 100; ++i) xs[static_cast<std::size_t>(i)] = i;
  const auto d = decimate_min_max(xs, {all_nan}, 10);
  ASSERT_EQ(d.x.size(), 10u);
  for (double v : d.ys[0]) EXPECT_TRUE(std::isnan(v));
}

}  // namespace
}  // namespace ats::reports

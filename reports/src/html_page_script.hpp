// html_page_script.hpp — the page's own CSS and JS (private to html_page.cpp).
#pragma once

#include <string_view>

namespace ats::reports::detail {

/// Layout and table styles of every report.
std::string_view page_css();
/// Installed first: window.onerror / unhandledrejection / console.error -> #ats-status data-errors.
std::string_view page_error_script();
/// Builds the uPlot charts from <script id="ats-chart-data" type="application/json">.
std::string_view page_chart_script();

}  // namespace ats::reports::detail

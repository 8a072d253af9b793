// html_assets.hpp — the charting library inlined into every HTML report.
//
// uPlot (https://github.com/leeoniya/uPlot, MIT) is installed from npm by scripts/setup
// into reports/web/node_modules (version pinned in reports/web/package-lock.json) and
// compiled into ats_reports at build time by cmake/embed_assets.cmake. Configuring the
// build without those files stops with "HTML report assets missing … run scripts/setup".
#pragma once

#include <string_view>

namespace ats::reports {

/// uPlot.iife.min.js as shipped (defines the global `uPlot`). Never empty.
std::string_view uplot_js();
/// uPlot.min.css as shipped.
std::string_view uplot_css();
/// The npm package version embedded, e.g. "1.6.32".
std::string_view uplot_version();

}  // namespace ats::reports

// web_assets.hpp — the pages of `ats serve`, compiled in.
//
// Every file of station/serve/web/ (index.html, style.css, the *.js views) is turned
// into a byte array at build time by station/serve/embed_web.cmake, so the server
// needs no files at run time. The charting library is uPlot from
// ats::reports::uplot_js() / uplot_css() (npm, pinned in reports/web): the pages load
// nothing from any other origin.
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace ats::station::serve {

struct WebFile {
  std::string_view name;   ///< file name in web/, e.g. "app.js"
  std::string_view bytes;  ///< its content
};

/// Every embedded file, sorted by name. Never empty in a built library.
const std::vector<WebFile>& web_files();

/// The file called `name`, nullopt when there is none.
std::optional<WebFile> find_web_file(std::string_view name);

/// MIME type for a file name by its extension ("text/html; charset=utf-8",
/// "text/javascript; charset=utf-8", "text/css; charset=utf-8", "image/png", …;
/// "application/octet-stream" for anything else).
std::string_view content_type_for(std::string_view name);

}  // namespace ats::station::serve

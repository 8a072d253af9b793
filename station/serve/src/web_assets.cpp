#include "ats/station/serve/web_assets.hpp"

namespace ats::station::serve {

std::optional<WebFile> find_web_file(std::string_view name) {
  for (const auto& f : web_files())
    if (f.name == name) return f;
  return std::nullopt;
}

std::string_view content_type_for(std::string_view name) {
  const auto ends = [&](std::string_view ext) { return name.ends_with(ext); };
  if (ends(".html")) return "text/html; charset=utf-8";
  if (ends(".js")) return "text/javascript; charset=utf-8";
  if (ends(".css")) return "text/css; charset=utf-8";
  if (ends(".json")) return "application/json";
  if (ends(".png")) return "image/png";
  if (ends(".svg")) return "image/svg+xml";
  return "application/octet-stream";
}

}  // namespace ats::station::serve

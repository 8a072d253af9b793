#include "ats/test/json_lines.hpp"

namespace ats::test {

std::vector<nlohmann::json> json_lines(std::string_view text) {
  std::vector<nlohmann::json> out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(start, end - start);
    start = end + 1;
    if (line.empty() || line.front() != '{') continue;
    auto j = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) out.push_back(std::move(j));
  }
  return out;
}

std::vector<nlohmann::json> json_lines_where(std::string_view text, const std::string& key,
                                             const std::string& value) {
  std::vector<nlohmann::json> out;
  for (auto& j : json_lines(text))
    if (j.contains(key) && j[key].is_string() && j[key].get<std::string>() == value) out.push_back(std::move(j));
  return out;
}

std::optional<nlohmann::json> last_json_line_where(std::string_view text, const std::string& key,
                                                    const std::string& value) {
  auto all = json_lines_where(text, key, value);
  if (all.empty()) return std::nullopt;
  return std::move(all.back());
}

}  // namespace ats::test

// toml_file.cpp — read_toml_file (toml_file.hpp).
#include "toml_file.hpp"

#include "ats/input/file.hpp"
#include "ats/input/text.hpp"

namespace ats::app {

std::optional<toml::table> read_toml_file(const std::filesystem::path& path, std::string& error) {
  const auto text = input::read_text_file(path, input::kMaxConfigFileBytes);
  if (!text) {
    error = input::format_input_error(path, text.error());
    return std::nullopt;
  }
  try {
    return toml::parse(*text, path.string());
  } catch (const toml::parse_error& e) {
    error = path.string() + ":" + std::to_string(e.source().begin.line) + ": " + input::printable(e.description());
    return std::nullopt;
  }
}

}  // namespace ats::app

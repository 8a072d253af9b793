// json_lines.hpp — the JSON lines `ats run --json` (and other --json commands
// that stream) print: one object per line.
#pragma once

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::test {

/// Every line of `text` that parses as a JSON object, in order. Lines that are
/// not JSON (a human message on a shared stream) are skipped, not fatal.
std::vector<nlohmann::json> json_lines(std::string_view text);

/// The objects whose `key` equals `value` (e.g. "type" == "progress").
std::vector<nlohmann::json> json_lines_where(std::string_view text, const std::string& key,
                                             const std::string& value);

/// The last object whose `key` equals `value`, if any.
std::optional<nlohmann::json> last_json_line_where(std::string_view text, const std::string& key,
                                                    const std::string& value);

}  // namespace ats::test

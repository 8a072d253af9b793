// toml_file.hpp — read a small TOML file a person hands to a command (the station
// config's [central] section, spec-limit files): one rule for the bytes and the
// syntax, so every such file fails with the same one-line message.
#pragma once

#include <toml++/toml.h>

#include <filesystem>
#include <optional>
#include <string>

namespace ats::app {

/// The TOML table in `path`: a regular UTF-8 text file below input::kMaxConfigFileBytes
/// (a FIFO or /dev/zero is refused, not read forever), then parsed.
/// nullopt with `error` set to one line when it cannot be:
///   - not readable, too large, not text: input::format_input_error's "FILE: …";
///   - a TOML syntax error: "FILE:LINE: <toml++'s description, printable>".
std::optional<toml::table> read_toml_file(const std::filesystem::path& path, std::string& error);

}  // namespace ats::app

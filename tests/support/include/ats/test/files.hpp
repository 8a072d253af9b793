// files.hpp — where the sources and binaries are, and whole-file reads/writes.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace ats::test {

/// The repository root (compiled in as ATS_SOURCE_DIR).
std::filesystem::path source_dir();
/// build/bin: every executable of the build (compiled in as ATS_BIN_DIR).
std::filesystem::path bin_dir();
/// source_dir() / relative, e.g. fixture("fixtures/plans/demo.toml").
std::filesystem::path fixture(std::string_view relative);

/// The whole file as bytes; throws std::runtime_error naming the path when it cannot be read.
std::string read_file(const std::filesystem::path& path);
/// Writes `bytes` to `path` (truncating); throws std::runtime_error naming the path on failure.
void write_file(const std::filesystem::path& path, std::string_view bytes);
/// Every occurrence of `from` in `text` replaced by `to`; returns how many were replaced.
int replace_all(std::string& text, std::string_view from, std::string_view to);

}  // namespace ats::test

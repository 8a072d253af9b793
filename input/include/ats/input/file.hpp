// file.hpp — read an input file: a regular file below a size limit (and, for text, clean text).
//
// Every reader of a file a person hands to ATS (plan, register map, CSV import, coefficient
// blob, rig parameters, trend spec) reads it through here, so `ats plan validate /dev/zero`,
// a FIFO, a directory or a 4 GB file are refused at once with one sentence instead of
// being read forever or reported as an internal error.
//
// Failures are values (InputError); nothing here throws for bad input.
#pragma once

#include "ats/input/text.hpp"

#include <cstddef>
#include <expected>
#include <filesystem>
#include <string>

namespace ats::input {

/// Size limits of the inputs (issue #14): data files (CSV imports) and everything else
/// (plans, register maps, blobs, rig and spec files), in bytes.
inline constexpr std::size_t kMaxDataFileBytes = std::size_t{256} << 20;   ///< 256 MiB
inline constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;   ///< 1 MiB

enum class InputErrorCode {
  not_found,    ///< no such file (or a path component is missing)
  not_regular,  ///< a directory, device, FIFO or socket
  too_large,    ///< more bytes than the limit
  unreadable,   ///< permission denied or an I/O error
  bad_text,     ///< not UTF-8, or a control character (line and column set)
};

struct InputError {
  InputErrorCode code = InputErrorCode::unreadable;
  std::string message;      ///< what is wrong, without the path: "is a directory, not a regular file"
  std::size_t line = 0;     ///< bad_text: 1-based line; 0 otherwise
  std::size_t column = 0;   ///< bad_text: 1-based character in the line; 0 otherwise
};

/// "PATH: MESSAGE" or "PATH:LINE:COLUMN: MESSAGE" (the path printed as given).
std::string format_input_error(const std::filesystem::path& path, const InputError& error);

/// The bytes of `path`, which must be a regular file (symbolic links are followed) of at
/// most `max_bytes` bytes. Opening never blocks (a FIFO is refused, not waited on) and
/// at most max_bytes + 1 bytes are ever read, so a file that grows while read, or a
/// /proc file that reports size 0, cannot make the read unbounded.
std::expected<std::string, InputError> read_regular_file(const std::filesystem::path& path, std::size_t max_bytes);

/// read_regular_file(), then the text rules of text.hpp (TAB and line ends allowed):
/// fails bad_text at the first offending character, with its line and column.
std::expected<std::string, InputError> read_text_file(const std::filesystem::path& path, std::size_t max_bytes);

/// The first issue of `text` (text.hpp rules for files) as an InputError, or nullopt.
std::optional<InputError> check_text(std::string_view text);

/// "1 MiB", "256 MiB", "300 bytes" — a limit for messages.
std::string format_bytes(std::size_t bytes);

}  // namespace ats::input

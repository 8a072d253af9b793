// run_log.hpp — the JSON lines a supervised `ats run --json` writes, read back.
//
// The station process writes its standard output to a log file (launch.hpp), never to
// a pipe: a pipe would break (SIGPIPE) when `ats serve` stops, and the run would die
// with it. The supervisor follows that file: LogTail reads what was appended since the
// last call and cuts it into whole lines; parse_run_line() sorts them by "type"
// (docs/run-engine.md, "Progress"): progress, message, verdict, summary; any other
// JSON object is kept as `other` (newer `ats run` lines pass through unchanged).
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station::serve {

enum class RunLineType { progress, message, verdict, summary, other };

struct RunLine {
  RunLineType type = RunLineType::other;
  nlohmann::json object;  ///< the whole line
};

/// The line as a RunLine; nullopt when it is not one JSON object (a human line).
std::optional<RunLine> parse_run_line(std::string_view line);

/// The run's GUID a line names: its "guid" when present (`ats run --json` lines give
/// the database id as an integer "run_id" with the GUID beside it), else a "run_id"
/// that is text (the older lines, where run_id was the GUID); nullopt otherwise.
std::optional<std::string> run_guid_of(const RunLine& line);

/// Cuts a byte stream into lines ('\n', a trailing '\r' removed). A line longer than
/// `max_line_bytes` is dropped whole and counted (a broken writer cannot make the
/// supervisor hold unbounded memory).
class LineSplitter {
 public:
  explicit LineSplitter(std::size_t max_line_bytes = 1 << 20) : max_(max_line_bytes) {}
  /// Whole lines completed by `bytes`, in order.
  std::vector<std::string> feed(std::string_view bytes);
  std::size_t dropped_lines() const { return dropped_; }

 private:
  std::size_t max_;
  std::string partial_;
  bool skipping_ = false;
  std::size_t dropped_ = 0;
};

/// Follows a file that another process appends to.
class LogTail {
 public:
  explicit LogTail(std::filesystem::path path) : path_(std::move(path)) {}
  /// Lines appended since the last call (from the start on the first call). A missing
  /// file reads as empty; a file that shrank (replaced) is read again from its start.
  std::vector<std::string> read_new_lines();
  const std::filesystem::path& path() const { return path_; }
  std::uint64_t offset() const { return offset_; }

 private:
  std::filesystem::path path_;
  std::uint64_t offset_ = 0;
  LineSplitter lines_;
};

}  // namespace ats::station::serve

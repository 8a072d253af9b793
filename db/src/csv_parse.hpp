// csv_parse.hpp — internal: reading the import CSV line by line (see csv_import.hpp).
//
// CsvReader walks the text once: the preamble (metadata lines and the header),
// then one data row per call. Both the check pass and the write pass of an
// import use it, so they decode every row identically.
#pragma once

#include "ats/db/csv_import.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::db::detail {

/// The columns the format knows. Order = order in messages listing them.
enum class CsvCol {
  device, time_s, temp_c, input_g, output, case_temp_c, pendulous_g, output_axis_g, position,
  setpoint_c, air_temp_c, cycle, segment, load_ohm,
  count_
};
inline constexpr std::size_t kCsvColCount = static_cast<std::size_t>(CsvCol::count_);

/// Canonical header name of a column ("output" without its unit).
std::string_view csv_col_name(CsvCol c);
/// "device, time_s, temp_c, input_g, output[mA|V], case_temp_c, …" for messages.
std::string csv_accepted_columns();

/// Collects issues: keeps the first `cap` (column and message made printable, one
/// line each), counts all.
class CsvIssueSink {
 public:
  explicit CsvIssueSink(std::size_t cap) : cap_(cap) {}
  void add(std::size_t line, std::string_view column, std::string message);
  /// Count `n` more issues without keeping them (beyond the cap).
  void count_more(std::size_t n) { count_ += n; }
  std::size_t count() const { return count_; }
  std::vector<CsvIssue> take() { return std::move(issues_); }

 private:
  std::size_t cap_;
  std::size_t count_ = 0;
  std::vector<CsvIssue> issues_;
};

/// `# key: value` lines before the header.
struct CsvMetadata {
  std::string station, operator_name, lot, model, started_at, notes;
  std::string temperature_source;  ///< "" or "device_sensor": temp_c is the device's sensor; "case": the case
  std::optional<double> load_ohm;
  std::size_t started_at_line = 0;
  std::vector<std::string> comments;  ///< other '#' lines before the header, without the '#'

};

/// Where each column sits in a data line (-1 = absent) and the output unit.
struct CsvLayout {
  std::array<int, kCsvColCount> index{};
  std::size_t field_count = 0;
  std::size_t header_line = 0;
  std::string output_unit;            ///< "mA" or "V"
  std::vector<std::string> names;     ///< header fields as written (trimmed)
  bool has(CsvCol c) const { return index[static_cast<std::size_t>(c)] >= 0; }
  int at(CsvCol c) const { return index[static_cast<std::size_t>(c)]; }
};

/// One decoded data row. Absent optional columns hold std::nullopt. The temperatures are
/// already mapped: temp_c is the device's own sensor (samples.dut_temp_c), case_temp_c the
/// case / fixture (fixture_temp_c) — the temp_c column lands in case_temp_c when the file
/// says `# temperature_source: case` (docs/csv-format.md "Temperatures").
struct CsvRow {
  std::size_t line = 0;
  std::string_view device;  ///< points into the text or the reader's scratch
  double time_s = 0, input_g = 0, output = 0;
  std::optional<double> temp_c, case_temp_c, pendulous_g, output_axis_g, position_deg, setpoint_c,
      air_temp_c, load_ohm;
  std::int64_t cycle = 0, segment = 0;
};

class CsvReader {
 public:
  /// `text` must outlive the reader; a UTF-8 byte-order mark is skipped.
  explicit CsvReader(std::string_view text);

  /// Read metadata lines and the header. false when the header is unusable
  /// (issues say why); data rows cannot be read then.
  bool read_preamble(CsvIssueSink& issues);

  enum class Next { row, bad_row, end };
  /// Decode the next data line into `row` (blank and '#' lines are skipped).
  /// bad_row: the line had issues (reported to `issues`), `row` is not valid.
  Next next_row(CsvRow& row, CsvIssueSink& issues);

  const CsvMetadata& metadata() const { return meta_; }
  const CsvLayout& layout() const { return layout_; }

 private:
  bool next_line(std::string_view& line);
  void read_metadata_line(std::string_view body, CsvIssueSink& issues);
  bool read_header(std::string_view line, CsvIssueSink& issues);
  bool split(std::string_view line, CsvIssueSink& issues);

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
  CsvMetadata meta_;
  CsvLayout layout_;
  std::vector<std::string_view> fields_;
  std::vector<std::string> scratch_;  ///< unquoted fields of the current line
};

/// Parse a finite decimal number (optional sign, exponent); nullopt otherwise.
std::optional<double> parse_number(std::string_view text);
/// Parse "YYYY-MM-DDTHH:MM:SS[.fff]Z" (or "+00:00"): seconds since 1970 UTC.
std::optional<double> parse_utc_iso8601(std::string_view text);
/// Seconds since 1970 UTC as "YYYY-MM-DDTHH:MM:SS.mmmZ".
std::string format_utc_iso8601(double epoch_s);
/// FNV-1a 64-bit hash of `bytes` as 16 lowercase hex digits.
std::string fnv1a64_hex(std::string_view bytes);
/// `text` quoted for a message, cut to 40 characters.
std::string quote_found(std::string_view text);

}  // namespace ats::db::detail

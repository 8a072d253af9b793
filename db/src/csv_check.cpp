// csv_check.cpp — the check pass of an import: every line, no database (see csv_import.hpp).
#include "ats/db/csv_import.hpp"

#include "csv_devices.hpp"
#include "csv_parse.hpp"

#include "ats/input/text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace ats::db {

using detail::CsvCol;
using detail::CsvIssueSink;
using detail::CsvReader;
using detail::CsvRow;

std::string format_csv_issue(std::string_view file, const CsvIssue& issue) {
  std::string out(file);
  if (issue.line > 0) out += ":" + std::to_string(issue.line);
  out += ": ";
  if (!issue.column.empty()) out += "column '" + issue.column + "': ";
  out += issue.message;
  return out;
}

namespace detail {

std::string fnv1a64_hex(std::string_view bytes) {
  // FNV-1a, 64-bit: h = (h XOR byte) * 1099511628211, from 14695981039346656037.
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace detail

namespace {

/// Bytes that are not UTF-8 and control characters, at their line; true when clean.
bool check_text(std::string_view text, const CsvImportOptions& options, CsvIssueSink& issues) {
  const auto found = input::find_text_issues(text, {}, options.max_issues);
  for (const auto& i : found) {
    issues.add(i.line, "", "character " + std::to_string(i.column) + ": " + i.message +
                               "; a CSV file is UTF-8 text without control characters (TAB, LF and CRLF allowed)");
  }
  // The rest are counted, not described: a Latin-1 file of 256 MiB may hold millions.
  if (!found.empty() && found.size() == options.max_issues) issues.count_more(input::count_text_issues(text) - found.size());
  const struct {
    const char* flag;
    const std::string* value;
  } text_options[] = {{"--station", &options.station},
                      {"--lot", &options.lot},
                      {"--model", &options.model},
                      {"--operator", &options.operator_name}};
  bool options_ok = true;
  for (const auto& o : text_options) {
    if (const auto problem = input::one_line_problem(*o.value)) {
      issues.add(0, "", std::string(o.flag) + ": expected one line without control characters: " + *problem);
      options_ok = false;
    }
  }
  return found.empty() && options_ok;
}

}  // namespace

CsvCheck check_csv(std::string_view text, const CsvImportOptions& options) {
  CsvCheck out;
  CsvIssueSink issues(options.max_issues);
  if (!check_text(text, options, issues)) {
    out.issue_count = issues.count();
    out.issues = issues.take();
    return out;
  }
  CsvReader reader(text);
  const bool header_ok = reader.read_preamble(issues);
  const auto& meta = reader.metadata();
  const auto& layout = reader.layout();

  detail::CsvDeviceIndex devices;
  std::vector<std::size_t> last_line;  // per device, line of its previous row
  std::vector<std::size_t> load_line;  // per device, line that set its load_ohm
  std::int64_t rows = 0;
  double last_time_s = 0;
  if (header_ok) {
    CsvRow row;
    while (true) {
      const auto next = reader.next_row(row, issues);
      if (next == CsvReader::Next::end) break;
      if (next == CsvReader::Next::bad_row) continue;
      const std::size_t d = devices.find_or_add(row.device);
      if (d == out.devices.size()) {
        out.devices.push_back({std::string(row.device), 0, row.time_s, row.time_s, std::nullopt});
        last_line.push_back(0);
        load_line.push_back(0);
      }
      CsvDeviceSummary& dev = out.devices[d];
      const std::string time_name = layout.names[static_cast<std::size_t>(layout.at(CsvCol::time_s))];
      if (dev.samples > 0 && !(row.time_s > dev.last_time_s)) {
        char msg[200], found[40];
        std::snprintf(msg, sizeof msg, "expected a time after %.9g s (line %zu, the previous row of device ",
                      dev.last_time_s, last_line[d]);
        std::snprintf(found, sizeof found, "%.9g", row.time_s);
        issues.add(row.line, time_name, std::string(msg) + dev.serial + "), got " + detail::quote_found(found));
      }
      if (row.load_ohm) {
        if (!dev.load_ohm) {
          dev.load_ohm = row.load_ohm;
          load_line[d] = row.line;
        } else if (*dev.load_ohm != *row.load_ohm) {
          char msg[200];
          std::snprintf(msg, sizeof msg, "expected the same load of %.9g ohm as line %zu for device ",
                        *dev.load_ohm, load_line[d]);
          issues.add(row.line, layout.names[static_cast<std::size_t>(layout.at(CsvCol::load_ohm))],
                     std::string(msg) + dev.serial + " (one load resistor per device and run)");
        }
      }
      if (row.time_s > dev.last_time_s || dev.samples == 0) dev.last_time_s = row.time_s;
      last_time_s = std::max(last_time_s, row.time_s);
      last_line[d] = row.line;
      ++dev.samples;
      ++rows;
    }
    if (rows == 0 && issues.count() == 0) {
      issues.add(0, "", "no data rows after the header (line " + std::to_string(layout.header_line) + ")");
    }
  }

  // Loads for devices without a load_ohm column: option, else metadata.
  const std::optional<double> shared_load = options.load_ohm ? options.load_ohm : meta.load_ohm;
  if (options.load_ohm && (*options.load_ohm <= 0 || !std::isfinite(*options.load_ohm))) {
    issues.add(0, "", "--load-ohm: expected a resistance in ohm > 0");
  }
  for (auto& dev : out.devices) {
    if (!dev.load_ohm) dev.load_ohm = shared_load;
  }
  if (header_ok && layout.output_unit == "V") {
    for (const auto& dev : out.devices) {
      if (!dev.load_ohm) {
        issues.add(layout.header_line, layout.names[static_cast<std::size_t>(layout.at(CsvCol::output))],
                   "readings in V need the load resistor (output_ma = volts / load_ohm * 1000): add a "
                   "'# load_ohm: OHMS' line, a load_ohm column or --load-ohm (device " + dev.serial + " has none)");
        break;
      }
    }
  }

  out.issue_count = issues.count();
  out.issues = issues.take();
  if (!out.ok()) {
    out.devices.clear();
    return out;
  }
  out.columns = layout.names;
  out.output_unit = layout.output_unit;
  out.temperature_source =
      meta.temperature_source != "case" && layout.has(CsvCol::temp_c) ? "device_sensor" : "case";
  out.station = options.station.empty() ? meta.station : options.station;
  out.lot = options.lot.empty() ? meta.lot : options.lot;
  out.model = options.model.empty() ? meta.model : options.model;
  out.operator_name = options.operator_name.empty() ? meta.operator_name : options.operator_name;
  if (!meta.started_at.empty()) {
    out.started_at_utc = detail::format_utc_iso8601(*detail::parse_utc_iso8601(meta.started_at));
  }
  out.notes = meta.notes;
  out.comments = meta.comments;
  out.rows = rows;
  out.last_time_s = last_time_s;
  out.content_hash = detail::fnv1a64_hex(text);
  return out;
}

}  // namespace ats::db

// csv_snapshot.cpp — the TOML text stored as runs.plan_toml of an imported run.
//
// No test plan ran at this station for an imported run; the snapshot records
// what was imported instead, so the run can be traced back to its file:
//
//   [import]
//   format = "ats-csv-1"
//   source_file = "fixtures/csv/good_two_orientation.csv"
//   content_fnv1a64 = "9f3a…"          <- duplicate detection looks for this line
//   …
//   [[import.device]]
//   serial = "SN1001"  samples = 600  load_ohm = 250.0
#include "csv_snapshot.hpp"

#include "csv_parse.hpp"

#include "ats/input/text.hpp"

#include <cstdio>

namespace ats::db::detail {
namespace {

std::string toml_double(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

bool has_column(const CsvCheck& c, std::string_view name) {
  for (const auto& n : c.columns) {
    std::string l = n;
    for (char& ch : l) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (l == name || (name == "position" && l == "position_deg")) return true;
  }
  return false;
}

}  // namespace

std::string content_hash_line(std::string_view hash) {
  return "content_fnv1a64 = " + input::toml_basic_string(hash);
}

std::string import_snapshot_toml(const CsvCheck& check, std::string_view source_file, std::size_t bytes,
                                 std::string_view imported_at_utc, bool started_at_given) {
  std::string t;
  t += "# ats import: a run measured elsewhere, brought in from a CSV file (docs/csv-format.md).\n";
  t += "[import]\n";
  t += "format = \"ats-csv-1\"\n";
  t += "source_file = " + input::toml_basic_string(source_file) + "\n";
  t += content_hash_line(check.content_hash) + "\n";
  t += "bytes = " + std::to_string(bytes) + "\n";
  t += "rows = " + std::to_string(check.rows) + "\n";
  t += "imported_at = " + input::toml_basic_string(imported_at_utc) + "\n";
  t += std::string("started_at_from = ") + (started_at_given ? "\"file\"" : "\"import time\"") + "\n";
  t += "output_unit = " + input::toml_basic_string(check.output_unit) + "\n";
  t += "temperature_source = " + input::toml_basic_string(check.temperature_source) + "\n";
  t += "columns = [";
  for (std::size_t i = 0; i < check.columns.size(); ++i) t += (i ? ", " : "") + input::toml_basic_string(check.columns[i]);
  t += "]\n";
  auto absent = [&](std::string_view col, std::string_view stored) {
    t += std::string(col) + " = " +
         (has_column(check, col) ? std::string("\"column\"") : "\"absent: stored as " + std::string(stored) + "\"") +
         "\n";
  };
  t += "comments = [";
  for (std::size_t i = 0; i < check.comments.size(); ++i) t += (i ? ", " : "") + input::toml_basic_string(check.comments[i]);
  t += "]\n";
  absent("case_temp_c", "NULL");
  absent("pendulous_g", "0");
  absent("output_axis_g", "0");
  absent("position", "NULL");
  for (const auto& d : check.devices) {
    t += "\n[[import.device]]\n";
    t += "serial = " + input::toml_basic_string(d.serial) + "\n";
    t += "samples = " + std::to_string(d.samples) + "\n";
    t += "first_time_s = " + toml_double(d.first_time_s) + "\n";
    t += "last_time_s = " + toml_double(d.last_time_s) + "\n";
    if (d.load_ohm) t += "load_ohm = " + toml_double(*d.load_ohm) + "\n";
  }
  return t;
}

}  // namespace ats::db::detail

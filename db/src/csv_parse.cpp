// csv_parse.cpp — metadata, header and row decoding of the import CSV (see csv_parse.hpp).
#include "csv_parse.hpp"

#include "ats/input/text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace ats::db::detail {
namespace {

/// |output| limit in its own unit (mA or V): 100 mA is ~77 g at 1.3 mA/g, far
/// beyond a 1 g test; a larger value is a unit or column mix-up.
constexpr double kMaxAbsOutput = 100.0;
constexpr double kMaxAbsPositionDeg = 360.0;
constexpr double kMaxLoadOhm = 1e9;
constexpr std::int64_t kMaxIndex = 1'000'000'000;

enum class Kind { text, real, integer };

struct ColSpec {
  std::string_view name;
  Kind kind;
  std::string_view what;  ///< "a temperature in degC", for messages
  double lo, hi;          ///< accepted closed range (load_ohm: lo exclusive)
  bool required;
};

// Indexed by CsvCol.
constexpr std::array<ColSpec, kCsvColCount> kSpecs{{
    {"device", Kind::text, "a serial number", 0, 0, true},
    {"time_s", Kind::real, "a time in s", 0, kCsvMaxTimeS, true},
    {"temp_c", Kind::real, "a temperature in degC", kCsvMinTempC, kCsvMaxTempC, false},  // or case_temp_c
    {"input_g", Kind::real, "an acceleration in g", -kCsvMaxAbsAccelG, kCsvMaxAbsAccelG, true},
    {"output", Kind::real, "a reading in the unit of the header", -kMaxAbsOutput, kMaxAbsOutput, true},
    {"case_temp_c", Kind::real, "a temperature in degC", kCsvMinTempC, kCsvMaxTempC, false},
    {"pendulous_g", Kind::real, "an acceleration in g", -kCsvMaxAbsAccelG, kCsvMaxAbsAccelG, false},
    {"output_axis_g", Kind::real, "an acceleration in g", -kCsvMaxAbsAccelG, kCsvMaxAbsAccelG, false},
    {"position", Kind::real, "an angle in degrees", -kMaxAbsPositionDeg, kMaxAbsPositionDeg, false},
    {"setpoint_c", Kind::real, "a temperature in degC", kCsvMinTempC, kCsvMaxTempC, false},
    {"air_temp_c", Kind::real, "a temperature in degC", kCsvMinTempC, kCsvMaxTempC, false},
    {"cycle", Kind::integer, "a whole number", 0, kMaxIndex, false},
    {"segment", Kind::integer, "a whole number", 0, kMaxIndex, false},
    {"load_ohm", Kind::real, "a resistance in ohm", 0, kMaxLoadOhm, false},
}};

constexpr std::array<std::string_view, 8> kMetaKeys{"station",    "operator", "lot",      "model",
                                                    "started_at", "notes",    "load_ohm", "temperature_source"};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string fmt(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string range_text(const ColSpec& s, CsvCol c) {
  if (c == CsvCol::load_ohm) return "> 0";
  if (c == CsvCol::time_s) return "in [0, " + std::to_string(static_cast<long long>(s.hi)) + "] (366 days)";
  return "in [" + fmt(s.lo) + ", " + fmt(s.hi) + "]";
}

std::optional<std::int64_t> parse_integer(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  std::int64_t v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size() || t.empty()) return std::nullopt;
  return v;
}

/// Keys this close to a known metadata key are taken for typos (opertor, note, load_ohms).
constexpr std::size_t kTypoDistance = 2;

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

/// The year of a date parse_utc_iso8601 accepted is inside the accepted years.
bool started_year_ok(std::string_view iso) {
  const int year = (iso[0] - '0') * 1000 + (iso[1] - '0') * 100 + (iso[2] - '0') * 10 + (iso[3] - '0');
  return year >= kCsvMinStartYear && year <= kCsvMaxStartYear;
}

bool is_identifier(std::string_view s) {
  if (s.empty()) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

std::string_view csv_col_name(CsvCol c) { return kSpecs[static_cast<std::size_t>(c)].name; }

std::string csv_accepted_columns() {
  std::string out;
  for (std::size_t i = 0; i < kCsvColCount; ++i) {
    if (i > 0) out += ", ";
    out += kSpecs[i].name;
    if (static_cast<CsvCol>(i) == CsvCol::output) out += "[mA|V]";
  }
  return out;
}

void CsvIssueSink::add(std::size_t line, std::string_view column, std::string message) {
  ++count_;
  // Printable: a header name or value quoted from the file never brings a TAB or a bad byte along.
  if (issues_.size() < cap_) issues_.push_back({line, input::printable(column), input::printable(message)});
}

std::optional<double> parse_number(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  if (t.empty()) return std::nullopt;
  double v = 0;
  const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<double> parse_utc_iso8601(std::string_view t) {
  // YYYY-MM-DDTHH:MM:SS then optional .fraction then Z or +00:00
  auto digits = [&](std::size_t at, std::size_t n) -> std::optional<int> {
    if (at + n > t.size()) return std::nullopt;
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) {
      if (!std::isdigit(static_cast<unsigned char>(t[i]))) return std::nullopt;
      v = v * 10 + (t[i] - '0');
    }
    return v;
  };
  if (t.size() < 20 || t[4] != '-' || t[7] != '-' || (t[10] != 'T' && t[10] != ' ') || t[13] != ':' ||
      t[16] != ':') {
    return std::nullopt;
  }
  const auto y = digits(0, 4), mo = digits(5, 2), d = digits(8, 2), h = digits(11, 2), mi = digits(14, 2),
             s = digits(17, 2);
  if (!y || !mo || !d || !h || !mi || !s) return std::nullopt;
  if (*mo < 1 || *mo > 12 || *d < 1 || *d > 31 || *h > 23 || *mi > 59 || *s > 60) return std::nullopt;
  std::size_t i = 19;
  double frac = 0;
  if (i < t.size() && t[i] == '.') {
    double scale = 0.1;
    ++i;
    const std::size_t start = i;
    while (i < t.size() && std::isdigit(static_cast<unsigned char>(t[i]))) {
      frac += (t[i] - '0') * scale;
      scale /= 10;
      ++i;
    }
    if (i == start) return std::nullopt;
  }
  const std::string_view zone = t.substr(i);
  if (zone != "Z" && zone != "+00:00") return std::nullopt;
  std::tm tm{};
  tm.tm_year = *y - 1900;
  tm.tm_mon = *mo - 1;
  tm.tm_mday = *d;
  tm.tm_hour = *h;
  tm.tm_min = *mi;
  tm.tm_sec = *s;
  const std::time_t epoch = timegm(&tm);
  // timegm normalises 31 February to March: refuse dates that moved.
  std::tm back{};
  gmtime_r(&epoch, &back);
  if (back.tm_mday != *d || back.tm_mon != *mo - 1) return std::nullopt;
  return static_cast<double>(epoch) + frac;
}

std::string format_utc_iso8601(double epoch_s) {
  double whole = std::floor(epoch_s);
  long ms = std::lround((epoch_s - whole) * 1000.0);
  if (ms >= 1000) {
    whole += 1;
    ms -= 1000;
  }
  const std::time_t t = static_cast<std::time_t>(whole);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", tm.tm_year + 1900, tm.tm_mon + 1,
                tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ms);
  return buf;
}

std::string quote_found(std::string_view text) {
  constexpr std::size_t kMaxShown = 40;
  std::string out = "\"";
  out += input::printable(text.substr(0, kMaxShown));
  if (text.size() > kMaxShown) out += "...";
  out += "\"";
  return out;
}

CsvReader::CsvReader(std::string_view text) : text_(text) {
  if (text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  layout_.index.fill(-1);
}

bool CsvReader::next_line(std::string_view& line) {
  if (pos_ >= text_.size()) return false;
  const std::size_t end = text_.find('\n', pos_);
  const std::size_t stop = end == std::string_view::npos ? text_.size() : end;
  line = text_.substr(pos_, stop - pos_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  pos_ = stop + 1;
  ++line_no_;
  return true;
}

void CsvReader::read_metadata_line(std::string_view body, CsvIssueSink& issues) {
  const std::size_t colon = body.find(':');
  const std::string_view raw_key = colon == std::string_view::npos ? "" : trim(body.substr(0, colon));
  if (!is_identifier(raw_key)) {  // free comment ("# exported by LabVIEW: v2" has a space)
    if (!trim(body).empty()) meta_.comments.emplace_back(trim(body));
    return;
  }
  const std::string key = lower(raw_key);
  const std::string_view value = trim(body.substr(colon + 1));
  if (std::find(kMetaKeys.begin(), kMetaKeys.end(), key) == kMetaKeys.end()) {
    // A near miss of a known key is a typo that would silently lose the value.
    for (auto k : kMetaKeys) {
      if (edit_distance(key, k) <= kTypoDistance) {
        std::string accepted;
        for (auto a : kMetaKeys) {
          if (!accepted.empty()) accepted += ", ";
          accepted += a;
        }
        issues.add(line_no_, "", "unknown metadata key '" + key + "' (did you mean '" + std::string(k) +
                                     "'?); accepted: " + accepted);
        return;
      }
    }
    meta_.comments.emplace_back(trim(body));
    return;
  }
  if (const auto problem = input::one_line_problem(value)) {
    issues.add(line_no_, "", "metadata key '" + key + "': expected one line without control characters, got " +
                                 quote_found(value) + ": " + *problem);
    return;
  }
  auto set_once = [&](std::string& field) {
    if (!field.empty()) {
      issues.add(line_no_, "", "metadata key '" + key + "' given twice");
      return;
    }
    if (value.empty()) issues.add(line_no_, "", "metadata key '" + key + "' has no value");
    field = std::string(value);
  };
  if (key == "station") set_once(meta_.station);
  else if (key == "operator") set_once(meta_.operator_name);
  else if (key == "lot") set_once(meta_.lot);
  else if (key == "model") set_once(meta_.model);
  else if (key == "notes") {
    if (!meta_.notes.empty()) meta_.notes += '\n';
    meta_.notes += value;
  }
  else if (key == "started_at") {
    set_once(meta_.started_at);
    meta_.started_at_line = line_no_;
    if (!value.empty() && !parse_utc_iso8601(value)) {
      issues.add(line_no_, "", "started_at: expected UTC ISO-8601 like 2026-11-30T08:00:00Z, got " +
                                   quote_found(value));
    } else if (!value.empty() && !started_year_ok(value)) {
      issues.add(line_no_, "", "started_at: expected a date in the years " + std::to_string(kCsvMinStartYear) + ".." +
                                   std::to_string(kCsvMaxStartYear) + ", got " + quote_found(value));
    }
  } else if (key == "temperature_source") {
    set_once(meta_.temperature_source);
    if (!value.empty() && value != "device_sensor" && value != "case")
      issues.add(line_no_, "", "temperature_source: expected device_sensor (temp_c is the device's own sensor) or "
                               "case (temp_c is the case temperature), got " + quote_found(value));
  } else if (key == "load_ohm") {
    const auto v = parse_number(value);
    if (meta_.load_ohm) issues.add(line_no_, "", "metadata key 'load_ohm' given twice");
    else if (!v || *v <= 0 || *v > kMaxLoadOhm) {
      issues.add(line_no_, "", "load_ohm: expected a resistance in ohm > 0, got " + quote_found(value));
    } else {
      meta_.load_ohm = v;
    }
  }
}

bool CsvReader::split(std::string_view line, CsvIssueSink& issues) {
  fields_.clear();
  if (line.find('"') == std::string_view::npos) {
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      if (comma == std::string_view::npos) {
        fields_.push_back(trim(line.substr(start)));
        return true;
      }
      fields_.push_back(trim(line.substr(start, comma - start)));
      start = comma + 1;
    }
  }
  // Quoted fields (RFC 4180 within one line): "a,b" and "say ""x""".
  scratch_.clear();
  scratch_.reserve(line.size() + 1);  // no reallocation: fields_ points into scratch_
  std::size_t i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::string field;
    if (i < line.size() && line[i] == '"') {
      ++i;
      bool closed = false;
      while (i < line.size()) {
        if (line[i] == '"') {
          if (i + 1 < line.size() && line[i + 1] == '"') {
            field += '"';
            i += 2;
            continue;
          }
          closed = true;
          ++i;
          break;
        }
        field += line[i++];
      }
      if (!closed) {
        issues.add(line_no_, "", "unterminated quote (a quoted field must end on the same line)");
        return false;
      }
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i < line.size() && line[i] != ',') {
        issues.add(line_no_, "", "unexpected text after a closing quote in field " +
                                     std::to_string(fields_.size() + 1));
        return false;
      }
    } else {
      const std::size_t comma = line.find(',', i);
      const std::size_t stop = comma == std::string_view::npos ? line.size() : comma;
      field = std::string(trim(line.substr(i, stop - i)));
      i = stop;
    }
    scratch_.push_back(std::move(field));
    fields_.push_back(scratch_.back());
    if (i >= line.size()) return true;
    ++i;  // the comma
  }
}

bool CsvReader::read_header(std::string_view line, CsvIssueSink& issues) {
  layout_.header_line = line_no_;
  if (!split(line, issues)) return false;
  const std::size_t before = issues.count();
  std::array<std::size_t, kCsvColCount> field_of{};
  bool output_named = false;  // an output column was there (its unit may have been refused)
  for (std::size_t f = 0; f < fields_.size(); ++f) {
    const std::string_view raw = fields_[f];
    layout_.names.emplace_back(raw);
    if (raw.empty()) {
      issues.add(line_no_, "", "empty column name in field " + std::to_string(f + 1));
      continue;
    }
    std::string name = lower(raw);
    std::string unit;
    if (const std::size_t br = name.find('['); br != std::string::npos) {
      if (name.back() != ']') {
        issues.add(line_no_, raw, "expected a unit in brackets at the end, e.g. output[mA]");
        continue;
      }
      unit = std::string(trim(raw.substr(br + 1, raw.size() - br - 2)));
      name = std::string(trim(std::string_view(name).substr(0, br)));
    }
    if (name == "position_deg") name = "position";
    std::size_t c = 0;
    while (c < kCsvColCount && kSpecs[c].name != name) ++c;
    if (c == kCsvColCount) {
      issues.add(line_no_, raw, "unknown column; accepted: " + csv_accepted_columns());
      continue;
    }
    if (layout_.index[c] >= 0) {
      issues.add(line_no_, raw, "column appears twice (fields " + std::to_string(field_of[c] + 1) + " and " +
                                    std::to_string(f + 1) + ")");
      continue;
    }
    if (static_cast<CsvCol>(c) == CsvCol::output) {
      output_named = true;
      if (unit.empty()) {
        issues.add(line_no_, raw, "the output column needs its unit in the header: output[mA] or output[V]");
        continue;
      }
      if (unit != "mA" && unit != "V") {
        issues.add(line_no_, raw, "unit '" + unit + "' not accepted; expected output[mA] or output[V]");
        continue;
      }
      layout_.output_unit = unit;
    } else if (!unit.empty()) {
      issues.add(line_no_, raw, "only the output column carries a unit in brackets; the others have it in "
                                "their name (expected '" + name + "')");
      continue;
    }
    layout_.index[c] = static_cast<int>(f);
    field_of[c] = f;
  }
  for (std::size_t c = 0; c < kCsvColCount; ++c) {
    if (kSpecs[c].required && layout_.index[c] < 0) {
      const bool seen_bad_output = static_cast<CsvCol>(c) == CsvCol::output && output_named;
      if (!seen_bad_output) {
        issues.add(line_no_, kSpecs[c].name,
                   std::string("missing required column (required: device, time_s, temp_c or case_temp_c, "
                               "input_g, output[mA|V])"));
      }
    }
  }
  // A temperature: the device's sensor (temp_c), the case (case_temp_c), or with
  // `# temperature_source: case` the case temperature in temp_c or case_temp_c (one of them).
  const bool temp = layout_.has(CsvCol::temp_c), case_temp = layout_.has(CsvCol::case_temp_c);
  if (meta_.temperature_source == "case" && temp && case_temp) {
    issues.add(line_no_, "case_temp_c", "with '# temperature_source: case' temp_c is the case temperature: give it "
                                        "in one column, temp_c or case_temp_c, not both");
  } else if (!temp && !case_temp) {
    issues.add(line_no_, "temp_c", "missing required column (required: device, time_s, temp_c or case_temp_c, "
                                   "input_g, output[mA|V]): temp_c is the device's own sensor, case_temp_c the "
                                   "case (the fit then finds the element's lag)");
  }
  layout_.field_count = fields_.size();
  return issues.count() == before;
}

bool CsvReader::read_preamble(CsvIssueSink& issues) {
  std::string_view line;
  while (next_line(line)) {
    const std::string_view t = trim(line);
    if (t.empty()) continue;
    if (t.front() == '#') {
      read_metadata_line(t.substr(1), issues);
      continue;
    }
    return read_header(line, issues);
  }
  issues.add(0, "", line_no_ == 0 ? "empty file: expected '# key: value' lines and a header such as "
                                    "device,time_s,temp_c,input_g,output[mA]"
                                  : "no header line: expected a line naming the columns, such as "
                                    "device,time_s,temp_c,input_g,output[mA]");
  return false;
}

CsvReader::Next CsvReader::next_row(CsvRow& row, CsvIssueSink& issues) {
  std::string_view line;
  while (next_line(line)) {
    const std::string_view t = trim(line);
    if (t.empty() || t.front() == '#') continue;
    if (!split(line, issues)) return Next::bad_row;
    if (fields_.size() != layout_.field_count) {
      issues.add(line_no_, "", "expected " + std::to_string(layout_.field_count) +
                                   " fields as in the header (line " + std::to_string(layout_.header_line) +
                                   "), got " + std::to_string(fields_.size()));
      return Next::bad_row;
    }
    row = CsvRow{};
    row.line = line_no_;
    bool ok = true;
    for (std::size_t c = 0; c < kCsvColCount; ++c) {
      const int f = layout_.index[c];
      if (f < 0) continue;
      const ColSpec& spec = kSpecs[c];
      const CsvCol col = static_cast<CsvCol>(c);
      const std::string_view text = fields_[static_cast<std::size_t>(f)];
      const std::string& header = layout_.names[static_cast<std::size_t>(f)];
      if (spec.kind == Kind::text) {
        if (text.empty()) {
          issues.add(line_no_, header, "expected a serial number, got an empty field");
          ok = false;
        } else if (const auto problem = input::one_line_problem(text)) {
          issues.add(line_no_, header, "expected a serial number without control characters, got " +
                                           quote_found(text) + ": " + *problem);
          ok = false;
        }
        row.device = text;
        continue;
      }
      if (spec.kind == Kind::integer) {
        const auto v = parse_integer(text);
        if (!v || *v < 0 || *v > kMaxIndex) {
          issues.add(line_no_, header, "expected a whole number >= 0, got " + quote_found(text));
          ok = false;
        } else {
          (col == CsvCol::cycle ? row.cycle : row.segment) = *v;
        }
        continue;
      }
      const auto v = parse_number(text);
      if (!v) {
        issues.add(line_no_, header, std::string(text.empty() ? "expected " : "expected a finite number, ") +
                                         std::string(spec.what) + ", got " +
                                         (text.empty() ? std::string("an empty field") : quote_found(text)));
        ok = false;
        continue;
      }
      const bool in_range = col == CsvCol::load_ohm ? (*v > 0 && *v <= spec.hi) : (*v >= spec.lo && *v <= spec.hi);
      if (!in_range) {
        issues.add(line_no_, header, "expected " + std::string(spec.what) + " " + range_text(spec, col) +
                                         ", got " + quote_found(text));
        ok = false;
        continue;
      }
      switch (col) {
        case CsvCol::time_s: row.time_s = *v; break;
        case CsvCol::temp_c: row.temp_c = *v; break;
        case CsvCol::input_g: row.input_g = *v; break;
        case CsvCol::output: row.output = *v; break;
        case CsvCol::case_temp_c: row.case_temp_c = *v; break;
        case CsvCol::pendulous_g: row.pendulous_g = *v; break;
        case CsvCol::output_axis_g: row.output_axis_g = *v; break;
        case CsvCol::position: row.position_deg = *v; break;
        case CsvCol::setpoint_c: row.setpoint_c = *v; break;
        case CsvCol::air_temp_c: row.air_temp_c = *v; break;
        case CsvCol::load_ohm: row.load_ohm = *v; break;
        default: break;
      }
    }
    if (meta_.temperature_source == "case" && row.temp_c) {  // the file's temp_c is the case
      row.case_temp_c = row.temp_c;
      row.temp_c.reset();
    }
    return ok ? Next::row : Next::bad_row;
  }
  return Next::end;
}

}  // namespace ats::db::detail

// ats_blob_tool — coefficient sets for firmware, from a JSON CoefficientSet (docs/coefficients.md).
//
//   ats_blob_tool blob   --json SET.json --out SET.bin     encode the blob (format of the set)
//   ats_blob_tool header --json SET.json --out SET.h       C99 header for firmware builds
//   ats_blob_tool json   --blob SET.bin [--out SET.json]   decode a blob (C++ decoder) to JSON
//   ats_blob_tool dump   --blob SET.bin                    annotated hex dump, field by field
//   ats_blob_tool grid   --json SET.json --out GRID.csv [--step-c S] [--margin-c M]
//        simulated dataset + the C++ model's expected compensation of every reading:
//        temperatures cal_min−M .. cal_max+M by S, a_i ∈ {−1, −0.5, 0, +0.5, +1} g,
//        output = K1(T)·(K0(T)+a_i) (unclipped instrument), expected = compensate(output, T).
//   ats_blob_tool series --json SET.json --out SERIES.csv [--interval-s S]
//        a simulated thermal cycle (soak, ramps at ±1 °C/min to beyond both ends of the range,
//        soaks) of an instrument obeying the set's full format-2 model (lag τ behind the case,
//        ±h on the branch of its element rate), one reading every S s alternating a_i = ±1 g,
//        with the C++ FirmwareCompensator's expected step() result for each reading.
// Exit codes: 0 ok, 1 bad input (message names file and field), 2 usage, 3 I/O failure.
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"
#include "ats/input/file.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

namespace {

using namespace ats::reports;

constexpr int kExitOk = 0, kExitBadInput = 1, kExitIo = 3;

/// A regular file of at most 1 MiB (a blob is a few hundred bytes, a set's JSON a few KiB);
/// on failure prints "PATH: why" and returns false.
bool read_file(const std::string& path, std::string& out) {
  auto bytes = ats::input::read_regular_file(path, ats::input::kMaxConfigFileBytes);
  if (!bytes) {
    std::cerr << ats::input::format_input_error(path, bytes.error()) << "\n";
    return false;
  }
  out = std::move(*bytes);
  return true;
}

int write_file(const std::string& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) {
    std::cerr << path << ": cannot write\n";
    return kExitIo;
  }
  return kExitOk;
}

int fail(const CoeffError& e) {
  std::cerr << e.message << " [" << to_string(e.code) << "]\n";
  return kExitBadInput;
}

// Loads a JSON CoefficientSet; on failure prints the reason and returns nullopt.
std::optional<CoefficientSet> load_json(const std::string& path, int& rc) {
  std::string text;
  if (!read_file(path, text)) {
    rc = kExitIo;
    return std::nullopt;
  }
  auto set = coefficient_set_from_json_text(text, path);
  if (!set) {
    rc = fail(set.error());
    return std::nullopt;
  }
  return set.value();
}

// Shortest text that reads back to the same binary64 value (std::to_chars round trip).
std::string g17(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

struct Field {
  std::size_t off, size;
  std::string name, value;
};

std::string text_at(const std::vector<std::uint8_t>& b, std::size_t off, std::size_t size) {
  std::string s;
  for (std::size_t i = off; i < off + size && b[i] != 0; ++i) s += static_cast<char>(b[i]);
  return "\"" + s + "\"";
}

// Field table of a decoded, valid blob (offsets of its format version).
std::vector<Field> fields_of(const std::vector<std::uint8_t>& b, const CoefficientSet& s) {
  std::vector<Field> f{
      {0, 4, "magic", "\"ATSC\""},
      {4, 2, "format_version (u16)", std::to_string(s.format_version)},
      {6, 1, "n_bias (u8)", std::to_string(s.bias_g.size())},
      {7, 1, "n_scale (u8)", std::to_string(s.scale.size())},
      {8, 4, "total_len (u32)", std::to_string(b.size())},
      {12, 4, "reserved (u32)", "0"},
      {16, 32, "device_serial (char[32])", text_at(b, 16, 32)},
      {48, 32, "model (char[32])", text_at(b, 48, 32)},
      {80, 8, "output_unit (char[8])", text_at(b, 80, 8)},
      {88, 48, "fit_guid (char[48])", text_at(b, 88, 48)},
      {136, 8, "fit_id (u64)", std::to_string(s.fit_id)},
      {144, 8, "created_unix_s (i64)",
       std::to_string(s.created_unix_s) + " = " + format_utc(s.created_unix_s)},
      {152, 8, "t_ref_c (f64)", g17(s.t_ref_c)},
      {160, 8, "cal_min_c (f64)", g17(s.cal_min_c)},
      {168, 8, "cal_max_c (f64)", g17(s.cal_max_c)},
      {176, 8, "k1_ref (f64, " + s.output_unit + "/g)", g17(s.k1_ref)},
  };
  std::size_t off = kBlobHeaderBytes;
  if (s.format_version == kFormatV2) {
    const std::pair<const char*, double> v2[] = {{"tau_s (f64, s)", s.tau_s},
                                                 {"hysteresis_g (f64, g)", s.hysteresis_g},
                                                 {"rate_coeff (f64, g/(degC/min))", s.rate_coeff_g_per_c_per_min},
                                                 {"rate_window_s (f64, s)", s.rate_window_s},
                                                 {"rate_deadband (f64, degC/min)", s.rate_deadband_c_per_min}};
    for (const auto& [name, value] : v2) {
      f.push_back({off, 8, name, g17(value)});
      off += 8;
    }
  }
  for (std::size_t k = 0; k < s.bias_g.size(); ++k, off += 8) {
    f.push_back({off, 8, "b_" + std::to_string(k) + " (f64, g/degC^" + std::to_string(k) + ")",
                 g17(s.bias_g[k])});
  }
  for (std::size_t k = 0; k < s.scale.size(); ++k, off += 8) {
    f.push_back({off, 8, "s_" + std::to_string(k + 1) + " (f64, 1/degC^" + std::to_string(k + 1) + ")",
                 g17(s.scale[k])});
  }
  char crc[16];
  std::snprintf(crc, sizeof crc, "0x%08X", crc32_ieee(std::span(b).first(off)));
  f.push_back({off, 4, "crc32 (u32, bytes 0.." + std::to_string(off - 1) + ")", crc});
  return f;
}

// offset | up to 16 bytes of hex per line | field | value (continuation lines for long fields)
std::string annotated_dump(const std::vector<std::uint8_t>& b, const CoefficientSet& s) {
  std::ostringstream o;
  std::string head = "offset  bytes (hex)";
  head.resize(58, ' ');
  head += "field";
  head.resize(58 + 31, ' ');
  o << head << "value\n";
  for (const Field& f : fields_of(b, s)) {
    for (std::size_t row = 0; row < f.size; row += 16) {
      char off[12];
      std::snprintf(off, sizeof off, "%04zX    ", f.off + row);
      std::string hex;
      for (std::size_t i = row; i < std::min(f.size, row + 16); ++i) {
        char h[4];
        std::snprintf(h, sizeof h, "%02X ", b[f.off + i]);
        hex += h;
      }
      hex.resize(50, ' ');
      std::string line = off + hex;
      if (row == 0) {
        std::string name = f.name;
        name.resize(std::max<std::size_t>(name.size() + 1, 31), ' ');
        line += name + f.value;
      }
      while (!line.empty() && line.back() == ' ') line.pop_back();
      o << line << "\n";
    }
  }
  return o.str();
}

/// Loads the coefficient set at json_path, turns it into bytes with `convert` and writes them
/// to out_path; the exit code of the first step that fails.
template <class Convert>
int convert_json_to_file(const std::string& json_path, const std::string& out_path, Convert convert) {
  int rc = kExitOk;
  auto set = load_json(json_path, rc);
  if (!set) return rc;
  auto bytes = convert(*set);
  if (!bytes) return fail(bytes.error());
  return write_file(out_path, bytes.value().data(), bytes.value().size());
}

int cmd_blob(const std::string& json_path, const std::string& out_path) {
  return convert_json_to_file(json_path, out_path, [](const CoefficientSet& s) { return encode_blob(s); });
}

int cmd_header(const std::string& json_path, const std::string& out_path) {
  return convert_json_to_file(json_path, out_path, [](const CoefficientSet& s) { return to_c_header(s); });
}

std::optional<std::pair<std::vector<std::uint8_t>, CoefficientSet>> load_blob(
    const std::string& path, int& rc) {
  std::string raw;
  if (!read_file(path, raw)) {
    rc = kExitIo;
    return std::nullopt;
  }
  std::vector<std::uint8_t> bytes(raw.begin(), raw.end());
  auto set = decode_blob(bytes);
  if (!set) {
    rc = fail(CoeffError{set.error().code, path + ": " + set.error().message});
    return std::nullopt;
  }
  return std::make_pair(std::move(bytes), set.value());
}

int cmd_json(const std::string& blob_path, const std::string& out_path) {
  int rc = kExitOk;
  auto loaded = load_blob(blob_path, rc);
  if (!loaded) return rc;
  const std::string text = to_json(loaded->second).dump(2) + "\n";
  if (out_path.empty()) {
    std::cout << text;
    return kExitOk;
  }
  return write_file(out_path, text.data(), text.size());
}

int cmd_dump(const std::string& blob_path) {
  int rc = kExitOk;
  auto loaded = load_blob(blob_path, rc);
  if (!loaded) return rc;
  std::cout << annotated_dump(loaded->first, loaded->second);
  return kExitOk;
}

int cmd_grid(const std::string& json_path, const std::string& out_path, double step_c,
             double margin_c) {
  if (!(step_c > 0.0) || !(margin_c >= 0.0)) {
    std::cerr << "grid: --step-c must be > 0 and --margin-c >= 0\n";
    return kExitBadInput;
  }
  int rc = kExitOk;
  auto set = load_json(json_path, rc);
  if (!set) return rc;
  const double accels_g[] = {-1.0, -0.5, 0.0, 0.5, 1.0};
  std::ostringstream o;
  o << "temp_c,accel_true_g,output,expected_accel_g,expected_flags,expected_temp_used_c\n";
  const double t0 = set->cal_min_c - margin_c, t1 = set->cal_max_c + margin_c;
  for (int i = 0;; ++i) {
    const double temp_c = t0 + step_c * i;
    if (temp_c > t1 + 1e-9) break;
    for (double a : accels_g) {
      const double output = predict_output(*set, a, temp_c);
      auto c = compensate(*set, output, temp_c);
      if (!c) return fail(c.error());
      const unsigned flags = c.value().flags();
      o << g17(temp_c) << ',' << g17(a) << ',' << g17(output) << ',' << g17(c.value().accel_g)
        << ',' << flags << ',' << g17(c.value().temp_used_c) << '\n';
    }
  }
  const std::string text = o.str();
  return write_file(out_path, text.data(), text.size());
}

/// Case temperature of the simulated cycle at time t_s: 30 min soak at T_ref, ramp at
/// 1 °C/min to cal_max + 5 °C, 30 min soak, ramp to cal_min − 5 °C, 30 min soak, back to T_ref.
struct Cycle {
  std::vector<std::pair<double, double>> knots;  ///< (time_s, temp_c), linear between
  explicit Cycle(const CoefficientSet& s) {
    constexpr double kSoakS = 1800.0, kRateCPerS = 1.0 / 60.0, kBeyondC = 5.0;
    double t = 0.0, temp = s.t_ref_c;
    auto to = [&](double target, double hold_s) {
      t += std::abs(target - temp) / kRateCPerS;
      temp = target;
      knots.push_back({t, temp});
      t += hold_s;
      knots.push_back({t, temp});
    };
    knots.push_back({0.0, temp});
    t = kSoakS;
    knots.push_back({t, temp});
    to(s.cal_max_c + kBeyondC, kSoakS);
    to(s.cal_min_c - kBeyondC, kSoakS);
    to(s.t_ref_c, kSoakS);
  }
  double end_s() const { return knots.back().first; }
  double case_c(double t_s) const {
    for (std::size_t i = 1; i < knots.size(); ++i)
      if (t_s <= knots[i].first)
        return knots[i - 1].second + (knots[i].second - knots[i - 1].second) * (t_s - knots[i - 1].first) /
                                         std::max(knots[i].first - knots[i - 1].first, 1e-9);
    return knots.back().second;
  }
};

int cmd_series(const std::string& json_path, const std::string& out_path, double interval_s) {
  if (!(interval_s > 0.0)) {
    std::cerr << "series: --interval-s must be > 0\n";
    return kExitBadInput;
  }
  int rc = kExitOk;
  auto set = load_json(json_path, rc);
  if (!set) return rc;
  const Cycle cycle(*set);
  // The instrument: element temperature lags the case by τ (small Euler sub-steps, independent
  // of the firmware's exact step), output = K1(T)·(K0(T) + a_i + h·sign(element rate)).
  constexpr int kSubSteps = 100;
  double element_c = cycle.case_c(0.0), previous_c = element_c;
  FirmwareCompensator unit(*set);
  std::ostringstream o;
  o << "time_s,case_temp_c,accel_true_g,output,expected_accel_g,expected_flags,expected_temp_used_c,"
       "expected_rate_c_per_min,expected_branch\n";
  for (int i = 0;; ++i) {
    const double t = interval_s * i;
    if (t > cycle.end_s()) break;
    if (i > 0) {
      previous_c = element_c;
      for (int k = 1; k <= kSubSteps; ++k) {
        const double ts = t - interval_s + interval_s * k / kSubSteps;
        element_c += set->tau_s > 0.0 ? (cycle.case_c(ts) - element_c) * (interval_s / kSubSteps) / set->tau_s
                                      : cycle.case_c(ts) - element_c;
      }
    }
    const double rate_c_per_min = (element_c - previous_c) / interval_s * 60.0;
    const double branch = rate_c_per_min > set->rate_deadband_c_per_min ? 1.0
                          : rate_c_per_min < -set->rate_deadband_c_per_min ? -1.0 : 0.0;
    const double a = i % 2 == 0 ? 1.0 : -1.0;
    const double output = predict_output(*set, a, element_c) +
                          set->k1_ref * (set->hysteresis_g * branch + set->rate_coeff_g_per_c_per_min * rate_c_per_min);
    const double case_c = cycle.case_c(t);
    auto c = unit.step(t, output, case_c);
    if (!c) return fail(c.error());
    o << g17(t) << ',' << g17(case_c) << ',' << g17(a) << ',' << g17(output) << ',' << g17(c.value().accel_g) << ','
      << c.value().flags() << ',' << g17(c.value().temp_used_c) << ',' << g17(c.value().rate_c_per_min) << ','
      << c.value().branch << '\n';
  }
  const std::string text = o.str();
  return write_file(out_path, text.data(), text.size());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ats_blob_tool: coefficient sets for firmware (docs/coefficients.md)"};
  app.require_subcommand(1);
  std::string json_path, blob_path, out_path;
  double step_c = 5.0, margin_c = 15.0, interval_s = 10.0;

  auto* blob = app.add_subcommand("blob", "encode a JSON CoefficientSet as a blob (the set's format version)");
  blob->add_option("--json", json_path, "CoefficientSet JSON")->required()->check(CLI::ExistingFile);
  blob->add_option("--out", out_path, "blob file to write")->required();
  auto* header = app.add_subcommand("header", "write a C99 header for firmware builds");
  header->add_option("--json", json_path, "CoefficientSet JSON")->required()->check(CLI::ExistingFile);
  header->add_option("--out", out_path, "header file to write")->required();
  auto* json = app.add_subcommand("json", "decode a blob (C++ decoder) and print it as JSON");
  json->add_option("--blob", blob_path, "blob file")->required()->check(CLI::ExistingFile);
  json->add_option("--out", out_path, "JSON file to write (default: stdout)");
  auto* dump = app.add_subcommand("dump", "annotated hex dump of a blob, field by field");
  dump->add_option("--blob", blob_path, "blob file")->required()->check(CLI::ExistingFile);
  auto* grid = app.add_subcommand("grid", "simulated readings + expected compensation (CSV)");
  grid->add_option("--json", json_path, "CoefficientSet JSON")->required()->check(CLI::ExistingFile);
  grid->add_option("--out", out_path, "CSV file to write")->required();
  grid->add_option("--step-c", step_c, "temperature step, degC")->capture_default_str();
  grid->add_option("--margin-c", margin_c, "degC beyond the calibrated range on each side")
      ->capture_default_str();

  auto* series = app.add_subcommand("series", "simulated thermal cycle + expected time-series compensation (CSV)");
  series->add_option("--json", json_path, "CoefficientSet JSON")->required()->check(CLI::ExistingFile);
  series->add_option("--out", out_path, "CSV file to write")->required();
  series->add_option("--interval-s", interval_s, "time between readings, s")->capture_default_str();

  CLI11_PARSE(app, argc, argv);
  if (*series) return cmd_series(json_path, out_path, interval_s);
  if (*blob) return cmd_blob(json_path, out_path);
  if (*header) return cmd_header(json_path, out_path);
  if (*json) return cmd_json(blob_path, out_path);
  if (*dump) return cmd_dump(blob_path);
  return cmd_grid(json_path, out_path, step_c, margin_c);
}

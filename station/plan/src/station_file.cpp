// station_file.cpp — the station file reader and the calibration rule (station_file.hpp).
#include "ats/station/plan/station_file.hpp"

#include "ats/input/file.hpp"
#include "ats/input/text.hpp"
#include "ats/station/plan/plan_toml_reader.hpp"

#include <toml++/toml.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>

namespace ats::station {
namespace {

const std::vector<std::string> kRoles = {"scanner", "positioner", "chamber"};

std::optional<std::chrono::year_month_day> civil_date(int y, unsigned m, unsigned d) {
  const std::chrono::year_month_day ymd{std::chrono::year{y}, std::chrono::month{m}, std::chrono::day{d}};
  if (!ymd.ok()) return std::nullopt;
  return ymd;
}

/// "YYYY-MM-DD" exactly.
std::optional<std::chrono::year_month_day> parse_date(const std::string& s) {
  int y = 0;
  unsigned m = 0, d = 0;
  char tail = 0;
  if (s.size() != 10 || std::sscanf(s.c_str(), "%4d-%2u-%2u%c", &y, &m, &d, &tail) != 3) return std::nullopt;
  return civil_date(y, m, d);
}

void read_due(TableReader& r, const toml::table& t, StationInstrument& inst) {
  r.allow("calibration_due");
  const toml::node* n = t.get("calibration_due");
  const std::string expected = "a date: calibration_due = 2027-03-31 (the last day the calibration is valid)";
  if (n == nullptr) {
    r.missing("calibration_due", expected);
    return;
  }
  std::optional<std::chrono::year_month_day> due;
  if (const auto* d = n->as_date()) {
    due = civil_date(d->get().year, d->get().month, d->get().day);
  } else if (const auto* s = n->as_string()) {
    due = parse_date(s->get());
  }
  if (!due) {
    r.error_at("calibration_due", "expected " + expected + ", found " + describe_node(*n));
    return;
  }
  inst.calibration_due = *due;
}

std::optional<StationInstrument> read_instrument(const toml::table& t, std::size_t i, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  TableReader r(t, "instrument[" + std::to_string(i) + "]", sink);
  StationInstrument inst;
  inst.line = static_cast<int>(t.source().begin.line);
  if (!r.has("role")) {
    r.allow("role");
    r.missing("role", "one of \"scanner\", \"positioner\", \"chamber\"");
  } else if (auto c = r.choice("role", kRoles)) {
    inst.role = kRoles[*c];
  }
  inst.asset = r.required_string("asset", "the instrument's asset number as a string").value_or("");
  inst.serial = r.string("serial", "the serial the instrument reports, as a string").value_or("");
  inst.model = r.string("model", "the model as a string").value_or("");
  read_due(r, t, inst);
  if (r.has("channels"))
    inst.channels = r.integer_list("channels", int_in_range("a scanner channel", 101, 399)).value_or(std::vector<int>{});
  r.allow("sensors");
  if (const toml::node* n = t.get("sensors")) {
    const auto* arr = n->as_array();
    bool good = arr != nullptr;
    for (std::size_t k = 0; good && k < arr->size(); ++k) {
      const auto* s = arr->get(k)->as_string();
      good = s != nullptr && !input::one_line_problem(s->get()) && !s->get().empty();
      if (good) inst.sensors.push_back(s->get());
    }
    if (!good) r.error_at("sensors", "expected an array of sensor names, e.g. sensors = [\"air\", \"product\"]");
  }
  r.finish();
  if (!sink.clean_since(before)) return std::nullopt;
  return inst;
}

}  // namespace

StationLoadResult load_station_text(const std::string& text, const std::filesystem::path& path) {
  StationLoadResult result;
  PlanErrorSink sink(path.string());
  const auto doc = parse_toml_text(text, path, "a station file", sink, result.errors);
  if (!doc) return result;
  StationFile file;
  file.path = path;
  TableReader root(*doc, "", sink);
  root.allow("central");  // read by `ats sync` / `ats run --sync` (central_config)
  if (const toml::table* st = root.sub_table("station", false)) {
    TableReader r(*st, "station", sink);
    file.station_id = r.required_string("id", "the station id as a string").value_or("");
    r.finish();
  }
  const auto tables = root.table_array("instrument", false);
  std::map<std::string, int> assets;  // asset → line of its first instrument
  for (std::size_t i = 0; i < tables.size(); ++i) {
    auto inst = read_instrument(*tables[i], i, sink);
    if (!inst) continue;
    if (auto [it, fresh] = assets.emplace(inst->asset, inst->line); !fresh) {
      sink.add(tables[i]->source(), "instrument[" + std::to_string(i) + "].asset",
               "asset \"" + inst->asset + "\" is already the instrument at line " + std::to_string(it->second) +
                   "; each instrument has its own asset number");
      continue;
    }
    file.instruments.push_back(std::move(*inst));
  }
  root.finish();
  if (sink.empty()) result.station = std::move(file);
  else result.errors = sink.take();
  return result;
}

StationLoadResult load_station_file(const std::filesystem::path& path) {
  auto text = input::read_regular_file(path, input::kMaxConfigFileBytes);
  if (!text) {
    StationLoadResult result;
    result.errors.push_back({path.string(), 0, 0, "", "cannot read the station file: " + text.error().message});
    return result;
  }
  return load_station_text(*text, path);
}

std::filesystem::path find_station_file(const std::string& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("ATS_STATION_CONFIG"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  for (const char* p : {"station.toml", "/etc/ats/station.toml"})
    if (std::filesystem::exists(p, ec)) return p;
  return {};
}

int days_until_due(const StationInstrument& instrument, std::chrono::year_month_day today) {
  return static_cast<int>((std::chrono::sys_days(instrument.calibration_due) - std::chrono::sys_days(today)).count());
}

CalibrationState calibration_state(const StationInstrument& instrument, std::chrono::year_month_day today) {
  const int days = days_until_due(instrument, today);
  if (days < 0) return CalibrationState::expired;
  if (days <= kCalibrationWarningDays) return CalibrationState::due_soon;
  return CalibrationState::ok;
}

std::string describe_calibration(const StationInstrument& instrument, std::chrono::year_month_day today) {
  const int days = days_until_due(instrument, today);
  auto plural = [](int n) { return std::to_string(n) + (n == 1 ? " day" : " days"); };
  switch (calibration_state(instrument, today)) {
    case CalibrationState::expired: return "expired " + plural(-days) + " ago";
    case CalibrationState::due_soon: return days == 0 ? "due today" : "due in " + plural(days);
    case CalibrationState::ok: break;
  }
  return "ok";
}

std::string date_text(std::chrono::year_month_day day) {
  char b[16];
  std::snprintf(b, sizeof b, "%04d-%02u-%02u", static_cast<int>(day.year()), static_cast<unsigned>(day.month()),
                static_cast<unsigned>(day.day()));
  return b;
}

std::chrono::year_month_day local_today() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  return *civil_date(tm.tm_year + 1900, static_cast<unsigned>(tm.tm_mon + 1), static_cast<unsigned>(tm.tm_mday));
}

std::string identity_serial(const std::string& identity) {
  std::vector<std::string> fields(1);
  for (char c : identity) {
    if (c == ',') fields.emplace_back();
    else fields.back() += c;
  }
  if (fields.size() != 4) return "";
  std::string s = fields[2];
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

InstrumentMatch match_instrument(const StationFile& file, const std::string& role, const std::string& reported_serial) {
  std::vector<const StationInstrument*> of_role;
  for (const auto& inst : file.instruments)
    if (inst.role == role) of_role.push_back(&inst);
  InstrumentMatch m;
  for (const auto* inst : of_role)
    if (!reported_serial.empty() && inst->serial == reported_serial) {
      m.instrument = inst;
      m.matched_by = "serial";
      return m;
    }
  const std::string reported = reported_serial.empty() ? "reports no serial" : "reports serial \"" + reported_serial + "\"";
  if (of_role.size() == 1) {
    m.instrument = of_role.front();
    m.matched_by = "role";
    if (!reported_serial.empty() || !m.instrument->serial.empty())
      m.note = "the " + role + " " + reported + ", the station file's " + role + " (asset " + m.instrument->asset +
               ", " + file.path.string() + ":" + std::to_string(m.instrument->line) + ") has serial \"" +
               m.instrument->serial + "\"";
    return m;
  }
  if (of_role.size() > 1)
    m.note = "the " + role + " " + reported + ", none of the station file's " + std::to_string(of_role.size()) + " " +
             role + "s has it (" + file.path.string() + ")";
  return m;
}

}  // namespace ats::station

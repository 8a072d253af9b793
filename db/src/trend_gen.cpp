// trend_gen.cpp — synthetic trend store (model in ats/db/trend_gen.hpp).
#include "ats/db/trend_gen.hpp"

#include "ats/db/statement.hpp"
#include "sql_util.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <random>
#include <string>

namespace ats::db {
namespace {

constexpr int kRunSpacingMin = 10;  // minutes between consecutive generated runs

// "YYYY-MM-DDTHH:MM:SS.000Z" + minutes. Returns "" when `start` is not in that form.
std::string add_minutes(const std::string& start, long minutes) {
  std::tm tm{};
  int ms = 0;
  if (std::sscanf(start.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d.%3dZ", &tm.tm_year, &tm.tm_mon,
                  &tm.tm_mday, &tm.tm_hour, &tm.tm_min, &tm.tm_sec, &ms) != 7) {
    return "";
  }
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const std::time_t t = ::timegm(&tm) + minutes * 60;
  std::tm out{};
  ::gmtime_r(&t, &out);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", out.tm_year + 1900,
                out.tm_mon + 1, out.tm_mday, out.tm_hour, out.tm_min, out.tm_sec, ms);
  return buf;
}

// Deterministic RFC 4122 v4-shaped GUID from the generator's RNG.
std::string guid_from(std::mt19937_64& rng) {
  const std::uint64_t a = rng(), b = rng();
  char buf[40];
  std::snprintf(buf, sizeof buf, "%08x-%04x-4%03x-%04x-%012llx",
                static_cast<unsigned>(a >> 32), static_cast<unsigned>((a >> 16) & 0xffff),
                static_cast<unsigned>(a & 0x0fff),
                static_cast<unsigned>(0x8000 | ((b >> 48) & 0x3fff)),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return buf;
}

struct DeviceTruth {
  double b0_g, k1_ma_per_g, b1_g_per_c, s1_per_c, tau_s, hyst_g;
  int lot;
  int step_run = 0;  // 0 = none
  double step_g = 0.0;
};

}  // namespace

std::string trend_gen_serial(int device_index) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "TG-%04d", device_index + 1);
  return buf;
}

Result<TrendGenSummary> generate_trend_store(Database& db, const TrendGenOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  TrendGenOptions o = options;
  if (o.step_run_min == 0) o.step_run_min = std::max(2, static_cast<int>(std::lround(0.5 * o.runs_per_device)));
  if (o.step_run_max == 0)
    o.step_run_max = std::max(o.step_run_min, static_cast<int>(std::lround(0.8 * o.runs_per_device)));
  auto bad = [](const std::string& m) {
    return std::unexpected(Error{ErrorCode::invalid_argument, "trend-gen: " + m});
  };
  if (o.devices < 1 || o.runs_per_device < 2 || o.lots < 1 || o.stations < 1) {
    return bad("devices >= 1, runs per device >= 2, lots >= 1 and stations >= 1 expected");
  }
  if (o.step_fraction < 0.0 || o.step_fraction > 1.0) return bad("step fraction must be in [0, 1]");
  if (o.step_run_min < 2 || o.step_run_max < o.step_run_min || o.step_run_max > o.runs_per_device) {
    return bad("step runs " + std::to_string(o.step_run_min) + ".." + std::to_string(o.step_run_max) +
               " must satisfy 2 <= min <= max <= runs per device (" + std::to_string(o.runs_per_device) + ")");
  }
  if (add_minutes(o.start_utc, 0).empty()) {
    return bad("start '" + o.start_utc + "' is not YYYY-MM-DDTHH:MM:SS.mmmZ");
  }
  auto existing = db.query_int("SELECT count(*) FROM runs");
  if (!existing) return std::unexpected(existing.error());
  if (existing.value() != 0) {
    return bad(db.path().string() + " already holds " + std::to_string(existing.value()) +
               " runs; trend-gen writes into an empty store");
  }

  std::mt19937_64 rng(o.seed);
  auto normal = [&](double mean, double sd) { return std::normal_distribution<double>(mean, sd)(rng); };
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };

  if (auto s = db.begin(); !s) return std::unexpected(s.error());
  auto fail = [&](const Error& e) {
    (void)db.rollback();
    return std::unexpected(detail::in_file(db, "trend-gen", e));
  };
  const std::string now = utc_now_iso8601();

  auto ins_station = Statement::prepare(db, "INSERT INTO stations(id, name, created_at) VALUES (?, ?, ?)");
  auto ins_lot = Statement::prepare(db, "INSERT INTO lots(id, name, created_at) VALUES (?, ?, ?)");
  auto ins_dev = Statement::prepare(
      db, "INSERT INTO devices(id, serial, model, lot_id, created_at) VALUES (?, ?, ?, ?, ?)");
  auto ins_run = Statement::prepare(
      db, "INSERT INTO runs(id, guid, station_id, operator, status, software_version, started_at,"
          " ended_at, notes, source) VALUES (?, ?, ?, 'trend-gen', 'completed', 'trend-gen', ?, ?, ?,"
          " 'station')");
  auto ins_rd = Statement::prepare(
      db, "INSERT INTO run_devices(run_id, device_id, slot, channel) VALUES (?, ?, 1, 101)");
  auto ins_par = Statement::prepare(
      db, "INSERT INTO run_parameters(run_id, device_id, name, value, sigma, unit) VALUES (?, ?, ?, ?, ?, ?)");
  for (auto* st : {&ins_station, &ins_lot, &ins_dev, &ins_run, &ins_rd, &ins_par}) {
    if (!*st) return fail(st->error());
  }

  for (int s = 0; s < o.stations; ++s) {
    Statement& st = ins_station.value();
    st.reset();
    st.bind(1, s + 1);
    st.bind(2, "TST-" + std::to_string(s + 1));
    st.bind(3, now);
    if (auto r = st.run(); !r) return fail(r.error());
  }
  std::vector<double> lot_bias(o.lots);
  for (int l = 0; l < o.lots; ++l) {
    lot_bias[l] = normal(0.0, o.lot_bias_sigma_g);
    char name[16];
    std::snprintf(name, sizeof name, "TLOT-%02d", l + 1);
    Statement& st = ins_lot.value();
    st.reset();
    st.bind(1, l + 1);
    st.bind(2, name);
    st.bind(3, now);
    if (auto r = st.run(); !r) return fail(r.error());
  }

  TrendGenSummary summary;
  std::vector<DeviceTruth> dev(o.devices);
  const int step_every = o.step_fraction > 0.0 ? static_cast<int>(std::lround(1.0 / o.step_fraction)) : 0;
  for (int d = 0; d < o.devices; ++d) {
    DeviceTruth& t = dev[d];
    t.b0_g = normal(0.0, 2e-3);
    t.k1_ma_per_g = uniform(1.2, 1.5);
    t.b1_g_per_c = normal(20e-6, 5e-6);
    t.s1_per_c = normal(150e-6, 25e-6);
    t.tau_s = uniform(30.0, 120.0);
    t.hyst_g = uniform(5e-6, 20e-6);
    t.lot = d * o.lots / o.devices;
    if (step_every > 0 && d % step_every == step_every - 1) {
      t.step_run = std::uniform_int_distribution<int>(o.step_run_min, o.step_run_max)(rng);
      t.step_g = (summary.steps.size() % 2 == 0 ? 1.0 : -1.0) * o.step_sigmas * o.bias_r2r_sigma_g;
      summary.steps.push_back({trend_gen_serial(d), t.step_run, t.step_g});
    }
    Statement& st = ins_dev.value();
    st.reset();
    st.bind(1, d + 1);
    st.bind(2, trend_gen_serial(d));
    st.bind(3, o.model);
    st.bind(4, t.lot + 1);
    st.bind(5, now);
    if (auto r = st.run(); !r) return fail(r.error());
  }

  auto put = [&](std::int64_t run, int device, const char* name, double value, double sigma,
                 const char* unit) -> Status {
    Statement& st = ins_par.value();
    st.reset();
    st.bind(1, run);
    st.bind(2, device);
    st.bind_text_static(3, name);
    st.bind(4, value);
    st.bind(5, sigma);
    st.bind_text_static(6, unit);
    ++summary.parameter_rows;
    return st.run();
  };

  std::int64_t run_id = 0;
  for (int j = 1; j <= o.runs_per_device; ++j) {
    for (int d = 0; d < o.devices; ++d) {
      const DeviceTruth& t = dev[d];
      ++run_id;
      const int station = (d + j) % o.stations;
      const std::string started = add_minutes(o.start_utc, (run_id - 1) * kRunSpacingMin);
      const bool step_here = t.step_run != 0 && j == t.step_run;
      Statement& r = ins_run.value();
      r.reset();
      r.bind(1, run_id);
      r.bind(2, guid_from(rng));
      r.bind(3, station + 1);
      r.bind(4, started);
      r.bind(5, add_minutes(started, kRunSpacingMin - 1));
      char note[96];
      std::snprintf(note, sizeof note, "trend-gen: injected bias step of %+.1f µg from this run on", t.step_g * 1e6);
      r.bind(6, step_here ? std::string(note) : std::string());
      if (auto s = r.run(); !s) return fail(s.error());
      Statement& rd = ins_rd.value();
      rd.reset();
      rd.bind(1, run_id);
      rd.bind(2, d + 1);
      if (auto s = rd.run(); !s) return fail(s.error());

      const double step = (t.step_run != 0 && j >= t.step_run) ? t.step_g : 0.0;
      const int dv = d + 1;
      for (Status s : {
               put(run_id, dv, "bias_tref_g",
                   t.b0_g + lot_bias[t.lot] + station * o.station_bias_step_g + normal(0.0, o.bias_r2r_sigma_g) + step,
                   2e-6, "g"),
               put(run_id, dv, "sf_tref", t.k1_ma_per_g * (1.0 + normal(0.0, 20e-6)),
                   5e-6 * t.k1_ma_per_g, "mA/g"),
               put(run_id, dv, "bias_b1_g_per_c", t.b1_g_per_c + normal(0.0, 0.2e-6), 0.1e-6, "g/degC"),
               put(run_id, dv, "sf_s1_per_c", t.s1_per_c + normal(0.0, 2e-6), 1e-6, "1/degC"),
               put(run_id, dv, "tau_s", t.tau_s + normal(0.0, 2.0), 1.0, "s"),
               put(run_id, dv, "hysteresis_g", t.hyst_g + normal(0.0, 1e-6), 0.5e-6, "g"),
               put(run_id, dv, "residual_rms_ug", 5.0 + 0.5 * station + normal(0.0, 0.3), 0.1, "ug"),
               put(run_id, dv, "bias_instability_ug", 1.5 + normal(0.0, 0.1), 0.05, "ug"),
           }) {
        if (!s) return fail(s.error());
      }
      ++summary.runs;
    }
  }
  if (auto s = db.commit(); !s) return fail(s.error());
  summary.devices = o.devices;
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

}  // namespace ats::db

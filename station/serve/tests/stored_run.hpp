// stored_run.hpp — a run of the demo plan written into a fresh database through the
// same functions the station uses (create_run, register_run_devices, add_event, the
// SampleWriter), with known values, for the view and history tests.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/test/files.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ats::station::serve::stored_run {

/// The demo plan's four devices, 1000 Ω loads, two angles (0°, 180°).
inline constexpr double kLoadOhm = 1000.0;
inline constexpr double kIntervalS = 10.0;

/// Output of device i at sample k and angle index j, V: distinct per reading.
inline double volts(std::size_t i, std::uint64_t k, std::size_t j) {
  return (j == 0 ? 1.0 : -1.0) * (1.25 + 0.01 * static_cast<double>(i)) + 1e-6 * static_cast<double>(k);
}
/// Device temperature at sample k, °C; fixture temperature is 0.5 °C above it.
inline double temp_c(std::uint64_t k) { return 20.0 + 0.1 * static_cast<double>(k); }

/// A writer with a small pool: the default pre-touches ~12 MB, which is most of a
/// test's time for a few hundred rows.
inline db::WriterOptions small_writer() {
  db::WriterOptions o;
  o.max_batch_samples = 2048;
  o.max_pending_samples = 1 << 16;
  return o;
}

struct Run {
  db::RowId id = 0;
  std::vector<db::RowId> device_ids;
  Plan plan;
};

inline Plan demo_plan(const std::vector<std::string>& serials = {}, const std::string& lot = "") {
  std::string text = test::read_file(test::fixture("fixtures/plans/demo.toml"));
  for (std::size_t i = 0; i < serials.size(); ++i)
    test::replace_all(text, "\"QA-000" + std::to_string(i + 1) + "\"", "\"" + serials[i] + "\"");
  if (!lot.empty()) test::replace_all(text, "\"L2026-12\"", "\"" + lot + "\"");
  auto loaded = load_plan_text(text, test::fixture("fixtures/plans/demo.toml"));
  EXPECT_TRUE(loaded.ok()) << format_plan_error(loaded.errors.at(0));
  return *loaded.plan;
}

/// A run of `plan` with samples 0..samples-1 (every device at both angles) and the
/// chamber log of each; status left `running`.
inline Run write_run(const std::filesystem::path& db_path, const Plan& plan, std::uint64_t samples,
                     const std::string& started_at = "") {
  Run r;
  r.plan = plan;
  auto db = db::Database::open(db_path);
  EXPECT_TRUE(db) << db.error().message;
  db::NewRun nr;
  nr.station = plan.station_id;
  nr.operator_name = plan.operator_name;
  nr.plan_path = plan.path.string();
  nr.plan_toml = plan.source_text;
  nr.started_at_utc = started_at;
  auto ref = db::create_run(db.value(), nr);
  EXPECT_TRUE(ref) << ref.error().message;
  r.id = ref.value().id;
  auto ids = register_run_devices(db.value(), r.id, plan);
  EXPECT_TRUE(ids) << ids.error().message;
  r.device_ids = ids.value();
  auto w = db::SampleWriter::open(db_path, small_writer());
  EXPECT_TRUE(w) << w.error().message;
  const std::size_t per_sample = plan.devices.size() * 2;
  for (std::uint64_t k = 0; k < samples; ++k) {
    const double t = static_cast<double>(k) * kIntervalS;
    for (std::size_t i = 0; i < plan.devices.size(); ++i)
      for (std::size_t j = 0; j < 2; ++j) {
        db::Sample s;
        s.run_id = r.id;
        s.device_id = r.device_ids[i];
        s.seq = static_cast<std::int64_t>(k * per_sample + i * 2 + j);
        s.time_s = t;
        s.setpoint_c = 22.0;
        s.air_temp_c = 21.0;
        s.fixture_temp_c = temp_c(k) + 0.5;
        s.dut_temp_c = temp_c(k);
        s.position_deg = j == 0 ? 0.0 : 180.0;
        s.raw_value = volts(i, k, j);
        w.value()->push(s);
      }
    db::ChamberLogEntry c;
    c.run_id = r.id;
    c.time_s = t;
    c.setpoint_c = 22.0;
    c.air_temp_c = 21.0;
    c.product_temp_c = temp_c(k) + 0.5;
    w.value()->push(c);
  }
  EXPECT_TRUE(w.value()->close());
  return r;
}

inline void add_event(const std::filesystem::path& db_path, db::RowId run, double t, db::EventKind kind,
                      const std::string& message) {
  auto db = db::Database::open(db_path);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db::add_event(db.value(), {run, t, kind, message, ""}));
}

inline void set_status(const std::filesystem::path& db_path, db::RowId run, db::RunStatus status) {
  auto db = db::Database::open(db_path);
  ASSERT_TRUE(db);
  ASSERT_TRUE(db::set_run_status(db.value(), run, status));
}

}  // namespace ats::station::serve::stored_run

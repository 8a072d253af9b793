// writer_fixture.hpp — a store with one run and a few devices, and a
// deterministic sample generator whose every field can be checked on read-back.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"
#include "ats/db/repository.hpp"
#include "ats/test/temp_dir.hpp"

#include <filesystem>
#include <stdexcept>
#include <vector>

namespace ats::db::testing {

struct RunFixture {
  std::filesystem::path path;  ///< the store's file
  RowId run_id = 0;
  std::vector<RowId> device_ids;
};

inline RunFixture make_run(const std::filesystem::path& path, int devices) {
  auto db = Database::open(path);
  if (!db) throw std::runtime_error(db.error().message);
  RunFixture f;
  f.path = path;
  NewRun nr;
  nr.station = "ST-TEST";
  nr.operator_name = "test";
  auto run = create_run(db.value(), nr);
  if (!run) throw std::runtime_error(run.error().message);
  f.run_id = run.value().id;
  for (int d = 0; d < devices; ++d) {
    auto id = upsert_device(db.value(), {"SN-" + std::to_string(d), "QA", "LOT-T"});
    if (!id) throw std::runtime_error(id.error().message);
    f.device_ids.push_back(id.value());
  }
  return f;
}

/// make_run on the store "ats.db" in `dir`.
inline RunFixture make_run(const test::TempDir& dir, int devices) { return make_run(dir / "ats.db", devices); }

/// Sample number `seq` of the fixture run: every field is a function of seq.
inline Sample sample_for(const RunFixture& f, std::int64_t seq) {
  Sample s;
  s.run_id = f.run_id;
  s.seq = seq;
  s.device_id = f.device_ids[static_cast<std::size_t>(seq) % f.device_ids.size()];
  s.time_s = 0.5 * static_cast<double>(seq);
  s.cycle = static_cast<std::int32_t>(seq / 1000);
  s.segment = static_cast<std::int32_t>(seq / 100);
  s.setpoint_c = 20.0 + 0.01 * static_cast<double>(seq % 5000);
  s.air_temp_c = s.setpoint_c - 0.25;
  s.fixture_temp_c = s.setpoint_c - 1.0;
  if (seq % 3 != 0) s.dut_temp_c = s.setpoint_c - 1.5;  // every third reading has no DUT sensor
  s.position_deg = (seq % 2 == 0) ? 0.0 : 180.0;
  s.raw_value = 1.25 + 1e-7 * static_cast<double>(seq);
  s.raw_unit = (seq % 2 == 0) ? "V" : "mA";
  return s;
}

}  // namespace ats::db::testing

// sync_trace_test.cpp — the traceability tables (station schema v6) through `ats sync`
// against a real PostgreSQL 15 server: a run's instruments arrive with the run, every
// firmware load by its guid, exact (text with tabs, timestamps, NULLs), and a second
// sync adds nothing.
#include "ats/db/central/sync.hpp"
#include "ats/db/run_instruments.hpp"
#include "ats/test/run_instruments.hpp"
#include "central_fixture.hpp"

#include <gtest/gtest.h>

namespace ats::db::central {
namespace sync_trace_test {

using testing::CentralDb;
using testing::StationStore;
using testing::sync;

void add_instruments(StationStore& s) {
  ASSERT_TRUE(add_run_instrument(s.db, test::expired_scanner_row(s.runs[0])));
  ASSERT_TRUE(add_run_instrument(s.db, test::bare_chamber_row(s.runs[0], 3600.5)));
}

void add_load(StationStore& s, const std::string& guid, const std::string& result) {
  ASSERT_TRUE(s.db.exec("INSERT INTO firmware_loads(guid, device_serial, crc32, result, detail, port, blob_path, "
                        "loaded_by, loaded_at) VALUES ('" + guid + "', 'A-1', 3735928559, '" + result +
                        "', '', '/dev/ttyUSB1', '/srv/out/A-1.bin', 'erin', '2026-04-02T10:00:00.000Z')"));
}

TEST(SyncTrace, ARunCarriesItsInstrumentsAndEveryFirmwareLoadArrivesOnceExact) {
  CentralDb central;
  StationStore st;
  add_instruments(st);
  add_load(st, "0b7f5a4e-1c2d-4e3f-8a9b-0c1d2e3f4a5b", "loaded");
  add_load(st, "1c8a6b5f-2d3e-4f40-9bac-1d2e3f4a5b6c", "failed");
  const SyncReport r = sync(st, central);
  EXPECT_TRUE(r.refusals.empty());
  EXPECT_EQ(r.runs_new, 3);
  EXPECT_EQ(r.loads_new, 2);
  EXPECT_EQ(central.count("run_instruments"), 2);
  EXPECT_EQ(central.count("firmware_loads"), 2);
  EXPECT_EQ(central.text("SELECT r.guid::text FROM run_instruments i JOIN runs r ON r.id = i.run_id LIMIT 1"),
            find_run(st.db, st.runs[0]).value().guid);
  EXPECT_EQ(central.text("SELECT identity || '|' || asset || '|' || calibration_due || '|' || calibration || '|' || "
                         "expired_allowed || '|' || ats_iso(recorded_at) || '|' || (provides::jsonb->'channels')::text "
                         "FROM run_instruments WHERE role = 'scanner'"),
            "Keysight Technologies,DAQ970A,MY59001234,A.03.02\twith a tab|AT-0042|2001-02-03|expired|1|"
            "2026-03-30T08:00:01.250Z|[101, 102]");
  EXPECT_EQ(central.text("SELECT coalesce(asset, 'NULL') || '|' || identity || '|' || time_s || '|' || matched_by "
                         "FROM run_instruments WHERE role = 'chamber'"),
            "NULL||3600.5|none");
  EXPECT_EQ(central.text("SELECT string_agg(result || ' ' || crc32 || ' ' || loaded_by || ' ' || ats_iso(loaded_at), ',' "
                         "ORDER BY result DESC) FROM firmware_loads"),
            "loaded 3735928559 erin 2026-04-02T10:00:00.000Z,failed 3735928559 erin 2026-04-02T10:00:00.000Z");

  const SyncReport again = sync(st, central);
  EXPECT_EQ(again.loads_new, 0);
  EXPECT_EQ(again.loads_present, 2);
  EXPECT_EQ(again.rows, 0);
  EXPECT_EQ(central.count("run_instruments"), 2);
  EXPECT_EQ(central.count("firmware_loads"), 2);
}

}  // namespace sync_trace_test
}  // namespace ats::db::central

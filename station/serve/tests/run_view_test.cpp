// The run page's model, fed from a stored run and from JSON lines.
#include "ats/station/serve/run_view.hpp"
#include "ats/station/serve/supervisor.hpp"
#include "ats/test/temp_dir.hpp"
#include "stored_run.hpp"

#include <gtest/gtest.h>

namespace ats::station::serve {
namespace run_view_test {

// Values are stored and read back as doubles, mA from V by ×1000/1000: exact up to rounding.
constexpr double kTol = 1e-9;

struct Fixture {
  test::TempDir dir{"ats-run-view"};
  std::filesystem::path db = dir.path() / "ats.db";
  stored_run::Run run = stored_run::write_run(db, stored_run::demo_plan(), 3);
  db::Database conn = std::move(db::Database::open(db)).value();
};

TEST(RunView, AStoredRunGivesChartRowsDevicesEventsAndState) {
  // GIVEN a run with 3 samples of 4 devices at 0° and 180°, state events and a verdict
  Fixture f;
  stored_run::add_event(f.db, f.run.id, 0.0, db::EventKind::state, "preconditioning: to +20 °C");
  stored_run::add_event(f.db, f.run.id, 10.0, db::EventKind::state, "running: segment 1");
  stored_run::add_event(f.db, f.run.id, 15.0, db::EventKind::fault, "scanner: timeout on channel 103");
  stored_run::add_event(f.db, f.run.id, 20.0, db::EventKind::info, "verdict PASS  QA-0001  completeness pass  temp_band pass");
  // WHEN the view reads everything
  auto v = RunView::open(f.conn, f.run.id);
  ASSERT_TRUE(v) << v.error().message;
  RunTail tail(f.run.id);
  auto d = tail.poll(f.conn);
  ASSERT_TRUE(d) << d.error().message;
  const auto updates = v.value().apply_delta(d.value());
  const auto snap = v.value().snapshot();
  // THEN one chart row per chamber-log row: air, setpoint, fixture (the plan has one), target
  ASSERT_EQ(snap["chart"]["t_s"].size(), 3u);
  EXPECT_NEAR(snap["chart"]["cols"][0][2].get<double>(), 21.0, kTol);
  EXPECT_NEAR(snap["chart"]["cols"][1][2].get<double>(), 22.0, kTol);
  EXPECT_NEAR(snap["chart"]["cols"][2][2].get<double>(), stored_run::temp_c(2) + 0.5, kTol);
  EXPECT_TRUE(snap["chart"]["cols"][3][2].is_number());  // the plan's target
  // AND per device the latest output at both angles in mA and its own temperature
  ASSERT_EQ(snap["devices"].size(), 4u);
  const auto& dev2 = snap["devices"][1];
  EXPECT_EQ(dev2["serial"], "QA-0002");
  EXPECT_EQ(dev2["readings"], 6);
  ASSERT_EQ(dev2["outputs"].size(), 2u);
  EXPECT_NEAR(dev2["outputs"][0]["output_ma"].get<double>(), stored_run::volts(1, 2, 0) / stored_run::kLoadOhm * 1000.0, kTol);
  EXPECT_NEAR(dev2["outputs"][1]["output_ma"].get<double>(), stored_run::volts(1, 2, 1) / stored_run::kLoadOhm * 1000.0, kTol);
  EXPECT_NEAR(dev2["temp_c"].get<double>(), stored_run::temp_c(2), kTol);
  // AND device rows: temperature and output at θ0 per device (two columns each)
  ASSERT_EQ(snap["device_rows"]["cols"].size(), 8u);
  EXPECT_NEAR(snap["device_rows"]["cols"][3][0].get<double>(), stored_run::volts(1, 0, 0), kTol);
  // AND the events in order, the state from the last state event, the stored verdict
  EXPECT_EQ(snap["events"].size(), 4u);
  EXPECT_EQ(snap["state"], "running");
  ASSERT_EQ(snap["verdicts"].size(), 1u);
  EXPECT_EQ(snap["verdicts"][0]["serial"], "QA-0001");
  EXPECT_EQ(snap["verdicts"][0]["verdict"], "pass");
  bool had_rows = false;
  for (const auto& u : updates) had_rows = had_rows || u.event == "rows";
  EXPECT_TRUE(had_rows);
}

TEST(RunView, TheTailReturnsOnlyWhatIsNew) {
  Fixture f;
  RunTail tail(f.run.id);
  auto first = tail.poll(f.conn);
  ASSERT_TRUE(first);
  EXPECT_EQ(first.value().chamber.size(), 3u);
  EXPECT_EQ(first.value().samples.size(), 3u * 8u);
  auto again = tail.poll(f.conn);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again.value().chamber.empty());
  EXPECT_TRUE(again.value().samples.empty());
  stored_run::add_event(f.db, f.run.id, 30.0, db::EventKind::warning, "late");
  auto ev = tail.poll(f.conn);
  ASSERT_TRUE(ev);
  ASSERT_EQ(ev.value().events.size(), 1u);
  EXPECT_EQ(ev.value().events[0].message, "late");
}

TEST(RunView, TheStateComesFromWhicheverSourceReportedTheLaterRunTime) {
  Fixture f;
  auto v = RunView::open(f.conn, f.run.id);
  ASSERT_TRUE(v);
  (void)v.value().apply_line(*parse_run_line(R"({"type":"progress","state":"paused","time_s":50})"));
  EXPECT_EQ(v.value().state(), "paused");
  // an older state event read later from the database does not go back in time
  stored_run::add_event(f.db, f.run.id, 40.0, db::EventKind::state, "running: segment 1");
  RunTail tail(f.run.id);
  (void)v.value().apply_delta(tail.poll(f.conn).value());
  EXPECT_EQ(v.value().state(), "paused");
  (void)v.value().apply_line(*parse_run_line(R"({"type":"progress","state":"running","time_s":60})"));
  EXPECT_EQ(v.value().state(), "running");
}

TEST(RunView, AVerdictLineKeepsItsMeasuredValues) {
  Fixture f;
  auto v = RunView::open(f.conn, f.run.id);
  ASSERT_TRUE(v);
  auto u = v.value().apply_line(*parse_run_line(
      R"({"type":"verdict","serial":"QA-0002","verdict":"fail","checks":[{"name":"abs_bias","status":"fail","value":6.1,"limit":5,"unit":"mg","detail":""}]})"));
  ASSERT_EQ(u.size(), 1u);
  EXPECT_EQ(u[0].event, "verdict");
  const auto snap = v.value().snapshot();
  ASSERT_EQ(snap["verdicts"].size(), 1u);
  EXPECT_EQ(snap["verdicts"][0]["checks"][0]["value"], 6.1);
}

TEST(RunView, AVeryLongRunStaysWithinTheRowLimitKeepingItsExtremes) {
  // GIVEN more chamber-log rows than the view keeps, with one spike in the middle
  test::TempDir dir("ats-run-view");
  const auto db_path = dir.path() / "ats.db";
  auto run = stored_run::write_run(db_path, stored_run::demo_plan(), 0);
  {
    auto w = db::SampleWriter::open(db_path, stored_run::small_writer());
    ASSERT_TRUE(w);
    for (std::size_t k = 0; k < RunView::kMaxRows + 500; ++k) {
      db::ChamberLogEntry c{run.id, static_cast<double>(k), 20.0, k == 5000 ? 99.0 : 20.0, 20.0};
      w.value()->push(c);
    }
    ASSERT_TRUE(w.value()->close());
  }
  auto conn = db::Database::open(db_path);
  auto snap = snapshot_of_stored_run(conn.value(), run.id);
  ASSERT_TRUE(snap) << snap.error().message;
  // WHEN decimated to the snapshot's 2000 rows THEN the spike survives (min/max buckets)
  const auto& air = snap.value()["chart"]["cols"][0];
  EXPECT_LE(air.size(), 2000u);
  double peak = 0;
  for (const auto& a : air) peak = std::max(peak, a.is_number() ? a.get<double>() : 0.0);
  EXPECT_EQ(peak, 99.0);
}

}  // namespace run_view_test
}  // namespace ats::station::serve

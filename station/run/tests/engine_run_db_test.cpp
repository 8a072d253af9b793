// DbRunRecorder and load_resume_point on a real SQLite store in a temp dir.
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/test/plan_toml.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

namespace ats::station {
namespace {

namespace fs = std::filesystem;

const std::string kPlan = R"(
[station]
id = "TS-DB"
operator = "unit"
[chamber]
transport = "tcp"
host = "127.0.0.1"
register_map = "watlow-f4t"
[scanner]
device = "/tmp/unused"
nplc = 1
channels = [101, 102, 103, 104]
[positioner]
device = "/tmp/unused-pos"
settle_s = 0.5
positions_deg = [0, 180]
[[devices]]
serial = "DB-1"
model = "QA-3000"
lot = "L-UNIT"
output_channel = 101
temp_channel = 102
load_ohm = 1000.0
[[devices]]
serial = "DB-2"
model = "QA-3000"
lot = "L-UNIT"
output_channel = 103
temp_channel = 104
load_ohm = 500.0
[profile]
[[profile.segments]]
kind = "ramp"
target_c = 30
rate_c_per_min = 1.0
[[profile.segments]]
kind = "hold"
duration_s = 600
[sampling]
interval_s = 2
)" + std::string(test::kRigLimitsToml) + R"([control]
mode = "cascade"
)";

struct Store {
  fs::path dir;
  Plan plan;
  std::optional<db::Database> db;
  std::unique_ptr<db::SampleWriter> writer;
  db::RowId run_id = 0;
  std::vector<db::RowId> device_ids;

  Store() {
    std::string templ = (fs::temp_directory_path() / "ats-engine-db-XXXXXX").string();
    dir = ::mkdtemp(templ.data());
    auto loaded = load_plan_text(kPlan, "db-plan.toml");
    EXPECT_TRUE(loaded.ok()) << (loaded.errors.empty() ? "" : format_plan_error(loaded.errors[0]));
    plan = *loaded.plan;
    auto d = db::Database::open(dir / "t.db");
    db.emplace(std::move(d).value());
    db::NewRun nr;
    nr.station = "TS-DB";
    run_id = db::create_run(*db, nr).value().id;
    device_ids = register_run_devices(*db, run_id, plan).value();
    writer = std::move(db::SampleWriter::open(dir / "t.db")).value();
  }
  ~Store() {
    if (writer) (void)writer->close();
    db.reset();
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

/// Sample k: both devices at both angles, segment / cycle as given (1-based).
RunSample sample(std::uint64_t k, int segment) {
  RunSample s;
  s.seq = k;
  s.time_s = 2.0 * static_cast<double>(k);
  s.cycle = 1;
  s.segment = segment;
  s.air_temp_c = 21.0;
  s.setpoint_c = 22.0;
  for (double angle : {0.0, 180.0})
    for (int d = 0; d < 2; ++d) {
      DeviceSampleReading r;
      r.device_index = d;
      r.position_deg = angle;
      r.a_i_g = angle == 0.0 ? 1.0 : -1.0;
      r.volts = (angle == 0.0 ? 1.3 : -1.3) + 0.001 * static_cast<double>(k);
      r.temp_c = 20.0 + 0.1 * static_cast<double>(k);
      s.readings.push_back(r);
    }
  return s;
}

TEST(DbRunRecorder, NumbersReadingsKTimesRPlusJAndStoresRawVolts) {
  Store st;
  DbRunRecorder rec(st.plan, *st.db, *st.writer, st.run_id, st.device_ids);
  ASSERT_EQ(readings_per_sample(st.plan), 4u);
  for (std::uint64_t k = 0; k < 5; ++k) rec.record_sample(sample(k, 1));
  RunSample gap = sample(5, 1);
  gap.readings[2].volts.reset();  // a failed reading writes no row
  rec.record_sample(gap);
  ASSERT_TRUE(rec.flush().has_value());
  const auto rows = db::read_samples(*st.db, st.run_id).value();
  ASSERT_EQ(rows.size(), 23u);
  for (std::size_t i = 0; i < 20; ++i) {
    EXPECT_EQ(rows[i].seq, static_cast<std::int64_t>(i));
    EXPECT_DOUBLE_EQ(rows[i].time_s, 2.0 * static_cast<double>(i / 4));
    EXPECT_EQ(rows[i].segment, 0);  // 0-based in the store
    EXPECT_EQ(rows[i].raw_unit, "V");
  }
  EXPECT_EQ(rows[20].seq, 20);
  EXPECT_EQ(rows[21].seq, 21);
  EXPECT_EQ(rows[22].seq, 23);  // seq 22 (the failed reading) unused
  EXPECT_DOUBLE_EQ(rows[1].raw_value, 1.3);
  EXPECT_EQ(rows[1].device_id, st.device_ids[1]);
  EXPECT_DOUBLE_EQ(*rows[1].dut_temp_c, 20.0);
}

TEST(DbRunRecorder, StoresTheStatusOfEachStateAndEvents) {
  Store st;
  DbRunRecorder rec(st.plan, *st.db, *st.writer, st.run_id, st.device_ids);
  ASSERT_TRUE(rec.record_status(RunState::running, "x").has_value());
  rec.record_event(1.5, db::EventKind::state, "running: x");
  ASSERT_TRUE(rec.record_status(RunState::interrupted, "y").has_value());
  EXPECT_EQ(db::find_run(*st.db, st.run_id).value().status, db::RunStatus::interrupted);
  const auto ev = db::events_for_run(*st.db, st.run_id).value();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_DOUBLE_EQ(ev[0].time_s, 1.5);
  EXPECT_FALSE(rec.first_error().has_value());
}

TEST(RunStatusFor, MapsTerminalStatesAndEverythingElseToRunning) {
  EXPECT_EQ(run_status_for(RunState::completed), db::RunStatus::completed);
  EXPECT_EQ(run_status_for(RunState::aborted), db::RunStatus::aborted);
  EXPECT_EQ(run_status_for(RunState::interrupted), db::RunStatus::interrupted);
  for (RunState s : {RunState::preparing, RunState::running, RunState::paused, RunState::suspended})
    EXPECT_EQ(run_status_for(s), db::RunStatus::running);
}

TEST(LoadResumePoint, ContinuesAfterTheLastStoredSampleInItsSegment) {
  Store st;
  DbRunRecorder rec(st.plan, *st.db, *st.writer, st.run_id, st.device_ids);
  for (std::uint64_t k = 0; k < 10; ++k) rec.record_sample(sample(k, 1));
  for (std::uint64_t k = 10; k < 16; ++k) rec.record_sample(sample(k, 2));  // hold from t = 20 s
  ASSERT_TRUE(rec.flush().has_value());
  const auto p = load_resume_point(*st.db, st.run_id, st.plan, st.device_ids).value();
  EXPECT_EQ(p.next_sample, 16u);
  EXPECT_EQ(p.segment_index, 1);
  EXPECT_DOUBLE_EQ(p.segment_elapsed_s, 30.0 - 20.0);
  EXPECT_EQ(p.samples_before, 16u);
  ASSERT_EQ(p.prior.size(), 2u);
  EXPECT_EQ(p.prior[1].readings.size(), 32u);
  // device 2 has a 500 Ω load: 1.3 V → 2.6 mA
  EXPECT_DOUBLE_EQ(p.prior[1].readings[0].output_ma, 2.6);
  EXPECT_DOUBLE_EQ(p.prior[1].readings[0].a_i_g, 1.0);
}

TEST(LoadResumePoint, SamplesThatStoredOnlyTheirChamberLogStillCountAndTheGridContinuesAfterThem) {
  Store st;
  DbRunRecorder rec(st.plan, *st.db, *st.writer, st.run_id, st.device_ids);
  for (std::uint64_t k = 0; k < 10; ++k) rec.record_sample(sample(k, 1));
  for (std::uint64_t k = 10; k < 25; ++k) {  // the scanner lost: no readings, the chamber log goes on
    RunSample s = sample(k, 1);
    for (auto& r : s.readings) r.volts.reset();
    rec.record_sample(s);
  }
  ASSERT_TRUE(rec.flush().has_value());
  const auto p = load_resume_point(*st.db, st.run_id, st.plan, st.device_ids).value();
  EXPECT_EQ(p.next_sample, 25u) << "after the last chamber_log row (t = 48 s), not the last sample (t = 18 s)";
  EXPECT_EQ(p.samples_before, 25u);
  EXPECT_EQ(p.prior[0].readings.size(), 20u);
}

TEST(LoadResumePoint, AnOperatorPauseInForceAtTheLastStateEventIsResumed) {
  Store st;
  DbRunRecorder rec(st.plan, *st.db, *st.writer, st.run_id, st.device_ids);
  rec.record_event(10.0, db::EventKind::state, "paused: operator pause",
                   R"({"from":"running","to":"paused","operator_pause":true})");
  rec.record_event(12.0, db::EventKind::operator_action, "stop requested (run left resumable)");
  rec.record_event(12.0, db::EventKind::state, "interrupted: operator stop",
                   R"({"from":"paused","to":"interrupted","operator_pause":true})");
  EXPECT_TRUE(load_resume_point(*st.db, st.run_id, st.plan, st.device_ids).value().paused);
  rec.record_event(20.0, db::EventKind::state, "running: operator resume",
                   R"({"from":"paused","to":"running","operator_pause":false})");
  EXPECT_FALSE(load_resume_point(*st.db, st.run_id, st.plan, st.device_ids).value().paused);
}

TEST(LoadResumePoint, ARunWithoutSamplesStartsAtTheBeginning) {
  Store st;
  const auto p = load_resume_point(*st.db, st.run_id, st.plan, st.device_ids).value();
  EXPECT_EQ(p.next_sample, 0u);
  EXPECT_EQ(p.segment_index, 0);
}

}  // namespace
}  // namespace ats::station

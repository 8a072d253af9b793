// End-to-end with an ESPEC chamber: `ats run` (a child process) of
// fixtures/plans/espec-short.toml, whose [chamber] names the espec-p300
// protocol file, against the virtual rig serving its ESPEC simulator on a pty
// (in this process, stepped time, advanced by the station through the rig's
// control block that SIM? names). The run completes with verdicts; the store
// holds the whole sample grid and the chamber's identity in the run's events.
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <algorithm>

namespace espec_run_e2e_test {

namespace fs = std::filesystem;
using namespace ats;

// espec-short.toml: 2 devices × 2 positions per sample, every 2 s; ramp 5 °C at 2 °C/min + hold 60 s.
constexpr std::int64_t kReadingsPerSample = 4;
constexpr double kNominalProfile_s = 210.0;
constexpr double kProfileSlack_s = 240.0;  // preconditioning and the cascade finishing its ramp
constexpr double kTargetC = 25.0;
// The cascade drives the air above the device target while it heats; the air reaching within
// a degree of the target shows the ESPEC setpoints arrived (the start is +20 °C).
constexpr double kAirBelowTargetC = 1.0;

TEST(EspecRunEndToEnd, AShortPlanOnTheEspecSimulatorRunsToCompletionWithVerdicts) {
  test::TempDir dir("ats-espec-e2e");
  const fs::path plan = test::place_plan(dir.path(), "fixtures/plans/espec-short.toml", "/tmp/ats-rig-espec");
  auto rig = test::start_rig(plan);
  ASSERT_TRUE(rig);
  EXPECT_EQ(rig->endpoints().chamber_protocol, "espec-p300");
  EXPECT_EQ(rig->endpoints().chamber, (dir / "chamber").string());
  test::SpawnOptions o;
  o.stdout_path = dir / "out.txt";
  o.merge_stderr = true;
  const int code = test::Child::spawn_ats({"run", plan.string(), "--db", (dir / "ats.db").string(), "--json"}, o)
                       .wait(std::chrono::seconds(240));
  const std::string out = test::read_file(dir / "out.txt");
  ASSERT_EQ(code, 0) << out;
  EXPECT_NE(out.find("\"type\":\"verdict\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"status\":\"completed\""), std::string::npos) << out;
  EXPECT_NE(out.find("rig-stepped"), std::string::npos) << "the station shares the rig's stepped time\n" << out;

  const test::StoredRun s = test::read_stored_run(dir / "ats.db");
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  ASSERT_FALSE(s.samples.empty());
  for (const auto& [k, n] : s.readings_per_tick(kReadingsPerSample)) EXPECT_EQ(n, kReadingsPerSample) << "sample " << k;
  EXPECT_GE(s.samples.back().time_s, kNominalProfile_s);
  EXPECT_LE(s.samples.back().time_s, kNominalProfile_s + kProfileSlack_s);
  // The setpoints went through the ESPEC face: the chamber log shows the air following them to +25 °C.
  double max_air_c = -1e9;
  for (const auto& e : s.chamber_log)
    if (e.air_temp_c) max_air_c = std::max(max_air_c, *e.air_temp_c);
  EXPECT_GT(max_air_c, kTargetC - kAirBelowTargetC);
}

}  // namespace espec_run_e2e_test

// End-to-end: `ats run` with the scanner on a raw SCPI socket (`device =
// "tcp://127.0.0.1:PORT"`), served by `ats rig --scanner-tcp` — both child
// processes. A run completes with the verdicts the serial scanner gives; a rig
// killed mid-run takes the scanner's socket with it, the run suspends, and it
// heals when the rig (and its scanner port) comes back.
#include "ats/db/records.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <thread>

namespace fs = std::filesystem;
using namespace ats;
using namespace std::chrono_literals;

namespace scanner_tcp_e2e {

// e2e-short.toml: 2 devices × 2 positions, sampled every 2 s.
constexpr std::int64_t kReadingsPerSample = 4;
constexpr auto kRunLimit = 240s;

/// e2e-short.toml in `dir` as `name`, the scanner at `scanner` ("" = its pty
/// path in `dir`), after `edit`.
fs::path plan_in(const fs::path& dir, const std::string& name, const std::string& scanner,
                 const std::function<void(std::string&)>& edit = {}) {
  const fs::path placed = test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", [&](std::string& t) {
    if (!scanner.empty())  // a socket has no bit rate
      test::replace_all(t, "device = \"" + dir.string() + "/scanner\"\nbaud = 115200",
                        "device = \"" + scanner + "\"");
    if (edit) edit(t);
  });
  const fs::path path = dir / name;
  fs::rename(placed, path);
  return path;
}

test::Child station(const fs::path& plan, const fs::path& db, const std::string& chamber, const fs::path& out) {
  test::SpawnOptions o;
  o.stdout_path = out;
  o.merge_stderr = true;
  return test::Child::spawn_ats({"run", plan.string(), "--db", db.string(), "--json", "--chamber", chamber}, o);
}

std::map<std::string, std::string> verdicts(const std::string& out) {
  std::map<std::string, std::string> v;
  for (const auto& j : test::json_lines_where(out, "type", "verdict")) v[j.value("serial", "")] = j.value("verdict", "");
  return v;
}

TEST(ScannerOverTcp, ARunOnTheRigsScannerSocketCompletesWithTheVerdictsOfTheSerialScanner) {
  test::TempDir dir("ats-scanner-tcp");
  // The same rig draw for both runs (--run-seed): the transport is all that differs.
  const fs::path serial_plan = plan_in(dir.path(), "serial.toml", "");
  auto serial_rig = test::spawn_rig(serial_plan, {"--port", "0", "--run-seed", "7"});
  ASSERT_TRUE(serial_rig);
  const int serial_code = station(serial_plan, dir / "serial.db", serial_rig->chamber(), dir / "serial.txt").wait(kRunLimit);
  ASSERT_EQ(serial_code, 0) << test::read_file(dir / "serial.txt");
  serial_rig->child.signal(SIGTERM);
  ASSERT_EQ(serial_rig->child.wait(10s), 0);

  auto rig = test::spawn_rig(serial_plan, {"--port", "0", "--run-seed", "7", "--scanner-tcp", "0"});
  ASSERT_TRUE(rig);
  const std::string scanner = rig->ready.value("scanner", "");
  const int port = rig->ready.value("scanner_port", 0);
  ASSERT_GT(port, 0) << rig->ready.dump();
  EXPECT_EQ(scanner, "tcp://127.0.0.1:" + std::to_string(port)) << "reported as the plan writes it";
  const fs::path tcp_plan = plan_in(dir.path(), "tcp.toml", scanner);
  const int code = station(tcp_plan, dir / "tcp.db", rig->chamber(), dir / "tcp.txt").wait(kRunLimit);
  const std::string out = test::read_file(dir / "tcp.txt");
  ASSERT_EQ(code, 0) << out;

  const test::StoredRun s = test::read_stored_run(dir / "tcp.db");
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_EQ(s.integrity, "ok");
  const test::StoredRun serial = test::read_stored_run(dir / "serial.db");
  EXPECT_EQ(s.samples.size(), serial.samples.size()) << "the same grid of samples";
  for (const auto& [k, n] : s.readings_per_tick(kReadingsPerSample)) EXPECT_EQ(n, kReadingsPerSample) << "sample " << k;
  const auto expected = verdicts(test::read_file(dir / "serial.txt"));
  ASSERT_EQ(expected.size(), 2u) << test::read_file(dir / "serial.txt");
  EXPECT_EQ(verdicts(out), expected) << out;
}

TEST(ScannerOverTcp, ARigKilledMidRunTakesTheScannerSocketAndTheRunHealsWhenItComesBack) {
  test::TempDir dir("ats-scanner-tcp");
  // Scaled time (×120: the run is about 3 s of wall time) so that simulated
  // time goes on while the rig is away; the state file brings its chamber back.
  const fs::path rig_plan = plan_in(dir.path(), "rig.toml", "", [](std::string& t) {
    t += "\n[recovery]\nclear_for_s = 10\nreconnect_min_s = 1\nreconnect_max_s = 4\n";
  });
  const std::string state = (dir / "rig-state.json").string();
  auto rig = test::spawn_rig(rig_plan, {"--time-scale", "120", "--port", "0", "--state", state, "--scanner-tcp", "0"});
  ASSERT_TRUE(rig);
  const int scanner_port = rig->ready.value("scanner_port", 0);
  ASSERT_GT(scanner_port, 0) << rig->ready.dump();
  const fs::path plan = plan_in(dir.path(), "tcp.toml", rig->ready.value("scanner", ""), [](std::string& t) {
    t += "\n[recovery]\nclear_for_s = 10\nreconnect_min_s = 1\nreconnect_max_s = 4\n";
  });
  const fs::path db = dir / "ats.db";
  test::Child st = station(plan, db, rig->chamber(), dir / "out.txt");
  ASSERT_TRUE(test::wait_for_count(db, "SELECT count(*) FROM samples", 10 * kReadingsPerSample, kRunLimit))
      << test::read_file(dir / "out.txt");

  rig->child.signal(SIGKILL);  // the scanner's socket goes with the process
  ASSERT_EQ(rig->child.wait(10s), -SIGKILL);
  fs::remove(dir / "positioner");  // its pty link, as an unplugged adapter's node (run_recovery_e2e_test.cpp)
  std::this_thread::sleep_for(250ms);
  auto back = test::spawn_rig(rig_plan, {"--time-scale", "120", "--port", std::to_string(rig->port()), "--state", state,
                                         "--scanner-tcp", std::to_string(scanner_port)});
  ASSERT_TRUE(back);
  EXPECT_EQ(back->ready.value("scanner_port", 0), scanner_port) << "the same endpoint";

  const int code = st.wait(kRunLimit);
  const test::StoredRun s = test::read_stored_run(db);
  ASSERT_EQ(code, 0) << s.event_dump() << test::read_file(dir / "out.txt");
  EXPECT_EQ(s.run.status, db::RunStatus::completed);
  EXPECT_EQ(s.integrity, "ok");
  const db::EventRecord* lost = s.find_event(db::EventKind::fault, "scanner link lost");
  ASSERT_NE(lost, nullptr) << s.event_dump();
  EXPECT_NE(lost->message.find("tcp://127.0.0.1:" + std::to_string(scanner_port)), std::string::npos)
      << "names the socket: " << lost->message;
  EXPECT_TRUE(s.has_event(db::EventKind::info, "scanner link restored after")) << s.event_dump();
  EXPECT_TRUE(s.has_event(db::EventKind::state, "suspended:")) << s.event_dump();
  EXPECT_TRUE(s.has_event(db::EventKind::state, "running: condition cleared after")) << s.event_dump();
}

}  // namespace scanner_tcp_e2e

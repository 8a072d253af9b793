// support_test.cpp — the shared test support (tests/support) does what the tests
// rely on: folders vanish, children are timed out and reaped, JSON lines parse.
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/json_lines.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <cctype>
#include <chrono>

namespace fs = std::filesystem;
using namespace std::chrono_literals;
namespace t = ats::test;

TEST(TestSupport, ATempDirExistsWhileAliveAndIsRemovedWithItsContents) {
  fs::path kept;
  {
    t::TempDir dir("ats-support");
    kept = dir.path();
    t::write_file(dir / "a.txt", "x");
    EXPECT_TRUE(fs::is_directory(kept));
    EXPECT_EQ(t::read_file(dir / "a.txt"), "x");
  }
  EXPECT_FALSE(fs::exists(kept));
}

TEST(TestSupport, AChildsExitCodeOutputAndEnvironmentAreWhatItDid) {
  const t::Ran r = t::run_ats({"--version"});
  EXPECT_EQ(r.code, 0) << r.err;
  ASSERT_FALSE(r.out.empty());
  EXPECT_TRUE(std::isdigit(static_cast<unsigned char>(r.out[0]))) << "a version such as 0.1.0+abc: " << r.out;

  t::SpawnOptions options;
  options.env = {"X=42"};
  t::Child c = t::Child::spawn("/bin/sh", {"-c", "echo out; echo err >&2; echo \"db=${ATS_DB:-unset} x=$X\"; exit 3"},
                               options);
  EXPECT_EQ(c.wait(10s), 3);
  EXPECT_EQ(c.stdout_text(), "out\ndb=unset x=42\n");
  EXPECT_EQ(c.stderr_text(), "err\n");
}

TEST(TestSupport, AChildPastItsTimeLimitIsKilledAndReportedAsTimedOut) {
  t::Child c = t::Child::spawn("/bin/sleep", {"30"});
  EXPECT_TRUE(c.running());
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(c.wait(200ms), t::kTimedOut);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_FALSE(c.running());
}

TEST(TestSupport, AChildKilledByASignalReportsMinusTheSignal) {
  t::Child c = t::Child::spawn("/bin/sleep", {"30"});
  c.signal(SIGTERM);
  EXPECT_EQ(c.wait(10s), -SIGTERM);
}

TEST(TestSupport, JsonLinesSkipWhatIsNotJsonAndSelectByKey) {
  const std::string text =
      "{\"type\":\"progress\",\"k\":1}\nnot json\n{\"type\":\"message\",\"text\":\"hi\"}\n"
      "{broken\n{\"type\":\"progress\",\"k\":2}";
  EXPECT_EQ(t::json_lines(text).size(), 3u);
  const auto progress = t::json_lines_where(text, "type", "progress");
  ASSERT_EQ(progress.size(), 2u);
  EXPECT_EQ(progress[1]["k"], 2);
  const auto last = t::last_json_line_where(text, "type", "message");
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ((*last)["text"], "hi");
  EXPECT_FALSE(t::last_json_line_where(text, "type", "summary").has_value());
}

TEST(TestSupport, ReplaceAllCountsAndReplacesEveryOccurrence) {
  std::string s = "/tmp/rig/a /tmp/rig/b";
  EXPECT_EQ(t::replace_all(s, "/tmp/rig", "/x/longer"), 2);
  EXPECT_EQ(s, "/x/longer/a /x/longer/b");
  EXPECT_EQ(t::replace_all(s, "", "y"), 0);
}

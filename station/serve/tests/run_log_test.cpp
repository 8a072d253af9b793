// Following the JSON lines a station process appends to its log file.
#include "ats/station/serve/run_log.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace ats::station::serve {
namespace run_log_test {

TEST(RunLog, LinesAreCutWhereverTheWritesEnd) {
  LineSplitter s;
  EXPECT_TRUE(s.feed("{\"type\":\"pro").empty());
  auto a = s.feed("gress\"}\r\n{\"a\":1}\n{\"b\"");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], "{\"type\":\"progress\"}");
  EXPECT_EQ(a[1], "{\"a\":1}");
  auto b = s.feed(":2}\n");
  ASSERT_EQ(b.size(), 1u);
  EXPECT_EQ(b[0], "{\"b\":2}");
}

TEST(RunLog, TheRunGuidIsTheGuidFieldWhenThereIsOneElseATextRunId) {
  const auto guid = [](const char* text) { return run_guid_of(*parse_run_line(text)); };
  // The newer `ats run --json` lines: the database id as run_id, the GUID beside it.
  EXPECT_EQ(guid(R"({"type":"progress","run_id":7,"guid":"0d34-new"})"), "0d34-new");
  // The older ones: run_id is the GUID.
  EXPECT_EQ(guid(R"({"type":"progress","run_id":"0d34-old"})"), "0d34-old");
  EXPECT_FALSE(guid(R"({"type":"progress","run_id":7})")) << "an integer id alone names no GUID";
  EXPECT_FALSE(guid(R"({"type":"message","text":"hello"})"));
}

TEST(RunLog, ALineLongerThanTheLimitIsDroppedWholeAndCounted) {
  LineSplitter s(16);
  auto out = s.feed(std::string(40, 'x') + "\nshort\n");
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], "short");
  EXPECT_EQ(s.dropped_lines(), 1u);
}

TEST(RunLog, LinesAreSortedByType) {
  EXPECT_EQ(parse_run_line(R"({"type":"progress","state":"running"})")->type, RunLineType::progress);
  EXPECT_EQ(parse_run_line(R"({"type":"message","text":"x"})")->type, RunLineType::message);
  EXPECT_EQ(parse_run_line(R"({"type":"verdict","serial":"A"})")->type, RunLineType::verdict);
  EXPECT_EQ(parse_run_line(R"({"type":"summary"})")->type, RunLineType::summary);
  EXPECT_EQ(parse_run_line(R"({"type":"lease","pid":1})")->type, RunLineType::other);
  EXPECT_FALSE(parse_run_line("run 1234 completed").has_value());
  EXPECT_FALSE(parse_run_line("{broken").has_value());
  EXPECT_FALSE(parse_run_line("[1,2]").has_value());
}

TEST(RunLog, TheTailReadsWhatWasAppendedSinceTheLastCall) {
  test::TempDir dir("ats-run-log");
  const auto file = dir.path() / "run.jsonl";
  LogTail tail(file);
  EXPECT_TRUE(tail.read_new_lines().empty());  // not there yet
  std::ofstream out(file);
  out << "{\"n\":1}\n{\"n\":" << std::flush;
  auto first = tail.read_new_lines();
  ASSERT_EQ(first.size(), 1u);
  out << "2}\n" << std::flush;
  auto second = tail.read_new_lines();
  ASSERT_EQ(second.size(), 1u);
  EXPECT_EQ(second[0], "{\"n\":2}");
  EXPECT_TRUE(tail.read_new_lines().empty());
}

}  // namespace run_log_test
}  // namespace ats::station::serve

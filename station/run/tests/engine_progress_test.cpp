#include "ats/station/run/progress.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sstream>

namespace ats::station {
namespace {

ProgressSnapshot sample_snapshot() {
  ProgressSnapshot p;
  p.run_id = 12;
  p.run_guid = "3f2a";
  p.state = "running";
  p.segment = 3;
  p.segment_count = 7;
  p.segment_label = "ramp to +70.0 °C";
  p.cycle = 1;
  p.cycle_count = 2;
  p.air_temp_c = 45.25;
  p.dut_temp_c = 43.14;
  p.rate_c_per_min = 1.0;
  p.samples = 1234;
  p.missed_deadlines = 2;
  p.time_s = 4321;
  p.eta_s = 7980;
  return p;
}

TEST(FormatDuration, PrintsHoursMinutesSeconds) {
  EXPECT_EQ(format_duration(3723), "1h02m03s");
  EXPECT_EQ(format_duration(245), "4m05s");
  EXPECT_EQ(format_duration(12.4), "12s");
  EXPECT_EQ(format_duration(-5), "0s");
}

TEST(FormatStatusLine, ShowsSegmentTemperaturesRateCountsAndEta) {
  const std::string line = format_status_line(sample_snapshot());
  EXPECT_EQ(line,
            "running | seg 3/7 ramp to +70.0 °C | cycle 1/2 | air +45.2 °C DUT +43.1 °C +1.00 °C/min"
            " | samples 1234 missed 2 | ETA 2h13m00s");
}

TEST(FormatStatusLine, ShowsDashesForUnknownReadings) {
  ProgressSnapshot p;
  p.state = "suspended";
  const std::string line = format_status_line(p);
  EXPECT_NE(line.find("air -- °C DUT -- °C -- °C/min"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA --"), std::string::npos) << line;
}

TEST(FormatProgressJson, IsOneParsableLineWithStableKeysAndNullForUnknown) {
  ProgressSnapshot p = sample_snapshot();
  p.dut_temp_c.reset();
  const std::string s = format_progress_json(p);
  EXPECT_EQ(s.find('\n'), std::string::npos);
  const auto j = nlohmann::json::parse(s);
  EXPECT_EQ(j["type"], "progress");
  EXPECT_EQ(j["run_id"], 12);      // the integer runs.id, as in every ATS JSON
  EXPECT_EQ(j["guid"], "3f2a");
  EXPECT_EQ(j["state"], "running");
  EXPECT_EQ(j["segment"], 3);
  EXPECT_DOUBLE_EQ(j["air_temp_c"].get<double>(), 45.25);
  EXPECT_TRUE(j["dut_temp_c"].is_null());
  EXPECT_EQ(j["samples"], 1234);
  EXPECT_EQ(j["missed_deadlines"], 2);
  EXPECT_DOUBLE_EQ(j["eta_s"].get<double>(), 7980);
}

TEST(ProgressPrinter, RewritesOneTtyLineAndBlanksLeftoversOfALongerLine) {
  std::ostringstream out;
  ProgressPrinter printer(out, ProgressMode::tty_line, 0.0);
  ProgressSnapshot p = sample_snapshot();
  printer.update(p, 0.0);
  const std::size_t first_len = out.str().size() - 1;  // minus the '\r'
  p.segment_label.clear();
  printer.update(p, 1.0);
  const std::string s = out.str();
  EXPECT_EQ(s.find('\n'), std::string::npos);
  const std::size_t second_start = s.rfind('\r');
  EXPECT_EQ(s.size() - second_start - 1, first_len);  // padded to the old length
  printer.finish();
  EXPECT_EQ(out.str().back(), '\n');
}

TEST(ProgressPrinter, ThrottlesUpdatesToTheMinimumPeriodUnlessForced) {
  std::ostringstream out;
  ProgressPrinter printer(out, ProgressMode::json_lines, 1.0);
  const ProgressSnapshot p = sample_snapshot();
  printer.update(p, 0.0);
  printer.update(p, 0.5);        // throttled
  printer.update(p, 0.6, true);  // forced
  printer.update(p, 1.7);        // a period after the last print
  int lines = 0;
  for (char c : out.str()) lines += c == '\n';
  EXPECT_EQ(lines, 3);
}

TEST(ProgressPrinter, PutsMessagesOnTheirOwnLineInEveryMode) {
  std::ostringstream tty;
  ProgressPrinter t(tty, ProgressMode::tty_line, 0.0);
  t.update(sample_snapshot(), 0.0);
  t.message("suspended: chamber link lost");
  EXPECT_NE(tty.str().find("\rsuspended: chamber link lost\n"), std::string::npos);

  std::ostringstream json;
  ProgressPrinter j(json, ProgressMode::json_lines, 0.0);
  j.message("hello");
  EXPECT_EQ(nlohmann::json::parse(json.str())["type"], "message");
}

TEST(ChooseProgressMode, JsonWinsThenTtyDecides) {
  EXPECT_EQ(choose_progress_mode(true, true), ProgressMode::json_lines);
  EXPECT_EQ(choose_progress_mode(false, true), ProgressMode::tty_line);
  EXPECT_EQ(choose_progress_mode(false, false), ProgressMode::plain_lines);
}

}  // namespace
}  // namespace ats::station

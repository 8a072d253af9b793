// station_file_test.cpp — the station file (station.toml): its reader (file:line:col
// errors like the plan's), the calibration rule on calendar dates, and how a connected
// instrument is matched to the file by the serial its identity reports.
#include "ats/station/plan/station_file.hpp"

#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/test/text_edit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <string>
#include <vector>

namespace station_file_test {

using ::testing::HasSubstr;
using namespace ats::station;
using namespace std::chrono;

constexpr const char* kGood = R"([station]
id = "ST-01"

[[instrument]]
role = "scanner"
asset = "AT-0042"
serial = "MY59001234"
model = "DAQ970A"
calibration_due = 2027-03-31
channels = [101, 102, 103]

[[instrument]]
role = "chamber"
asset = "CH-7"
calibration_due = "2027-01-05"
sensors = ["air", "product"]

[central]
url = "postgresql://st_a@central/ats"
)";

StationLoadResult load(const std::string& text) { return load_station_text(text, "station.toml"); }

/// The one error of `text`, formatted "file:line:col: …".
std::string one_error(const std::string& text) {
  const auto r = load(text);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.errors.size(), 1u);
  return r.errors.empty() ? "" : format_plan_error(r.errors.front());
}

using ats::test::replace_once;

TEST(StationFile, AGoodFileGivesItsStationAndInstrumentsWithTheirDatesAndWhatTheyProvide) {
  const auto r = load(kGood);
  ASSERT_TRUE(r.ok()) << (r.errors.empty() ? "" : format_plan_error(r.errors.front()));
  const StationFile& f = *r.station;
  EXPECT_EQ(f.station_id, "ST-01");
  ASSERT_EQ(f.instruments.size(), 2u);
  EXPECT_EQ(f.instruments[0].role, "scanner");
  EXPECT_EQ(f.instruments[0].serial, "MY59001234");
  EXPECT_EQ(f.instruments[0].calibration_due, year{2027} / 3 / 31);
  EXPECT_EQ(f.instruments[0].channels, (std::vector<int>{101, 102, 103}));
  EXPECT_EQ(f.instruments[0].line, 4);
  EXPECT_EQ(f.instruments[1].calibration_due, year{2027} / 1 / 5) << "a \"YYYY-MM-DD\" string is a date too";
  EXPECT_EQ(f.instruments[1].sensors, (std::vector<std::string>{"air", "product"}));
}

/// kGood with `from` replaced by `to`, and a piece of the one error it must give.
struct Mistake {
  std::string from, to, error;
};

TEST(StationFile, EachMistakeIsOneErrorAtItsLineAndColumnNamingTheKeyAndWhatWasExpected) {
  for (const Mistake& m : std::vector<Mistake>{
           {"role = \"chamber\"", "role = \"oven\"", "station.toml:13:8"},
           {"role = \"chamber\"", "role = \"oven\"", "chamber"},
           {"2027-03-31", "\"2027-02-30\"", "station.toml:9:19: instrument[0].calibration_due: expected a date"},
           {"model = ", "modle = ", "model"},
           {"calibration_due = 2027-03-31\n", "", "instrument[0].calibration_due"},
           {"asset = \"CH-7\"", "asset = \"AT-0042\"", "asset \"AT-0042\" is already the instrument at line 4"},
           {"channels = [101, 102, 103]", "channels = [101, 7]", "instrument[0].channels"},
           {"model = \"DAQ970A\"", "model = \"DAQ\xff\"", "station.toml:8:"},
       }) {
    SCOPED_TRACE("'" + m.from + "' -> '" + m.to + "'");
    EXPECT_THAT(one_error(replace_once(kGood, m.from, m.to)), HasSubstr(m.error));
  }
}

TEST(StationFile, WhatIsNotARegularTextFileIsRefusedWithoutReadingIt) {
  ats::test::TempDir dir("ats-station-file");
  const auto fifo = dir.path() / "fifo.toml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto r = load_station_file(fifo);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(format_plan_error(r.errors.front()), HasSubstr("cannot read the station file"));
  EXPECT_FALSE(load_station_file(dir.path() / "missing.toml").ok());
}

TEST(StationFile, TheDueDateIsTheLastValidDayAndThirtyDaysBeforeItSayDueInNDays) {
  StationInstrument inst;
  inst.calibration_due = year{2027} / 3 / 31;
  EXPECT_EQ(calibration_state(inst, year{2027} / 3 / 31), CalibrationState::due_soon);
  EXPECT_EQ(describe_calibration(inst, year{2027} / 3 / 31), "due today");
  EXPECT_EQ(calibration_state(inst, year{2027} / 4 / 1), CalibrationState::expired);
  EXPECT_EQ(describe_calibration(inst, year{2027} / 4 / 1), "expired 1 day ago");
  EXPECT_EQ(describe_calibration(inst, year{2027} / 3 / 1), "due in 30 days");  // kCalibrationWarningDays
  EXPECT_EQ(describe_calibration(inst, year{2027} / 2 / 28), "ok");             // 31 days before
  EXPECT_EQ(days_until_due(inst, year{2026} / 3 / 31), 365);
  EXPECT_EQ(date_text(inst.calibration_due), "2027-03-31");
}

TEST(StationFile, AConnectedInstrumentIsFoundBySerialElseByItsRoleAloneWithANote) {
  auto r = load(replace_once(kGood, "[central]", "[[instrument]]\nrole = \"scanner\"\nasset = \"AT-0043\"\n"
                                             "serial = \"MY59009999\"\ncalibration_due = 2027-06-01\n\n[central]"));
  ASSERT_TRUE(r.ok());
  const StationFile& f = *r.station;
  EXPECT_EQ(identity_serial("Keysight Technologies,DAQ970A, MY59009999 ,A.03.02"), "MY59009999");
  EXPECT_EQ(identity_serial("no commas"), "");
  const auto by_serial = match_instrument(f, "scanner", "MY59009999");
  ASSERT_NE(by_serial.instrument, nullptr);
  EXPECT_EQ(by_serial.instrument->asset, "AT-0043");
  EXPECT_EQ(by_serial.matched_by, "serial");
  EXPECT_TRUE(by_serial.note.empty());
  const auto two_none = match_instrument(f, "scanner", "OTHER");
  EXPECT_EQ(two_none.instrument, nullptr) << "two scanners, neither with the serial: no guess";
  EXPECT_THAT(two_none.note, HasSubstr("reports serial \"OTHER\", none of the station file's 2 scanners"));
  const auto by_role = match_instrument(f, "chamber", "");
  ASSERT_NE(by_role.instrument, nullptr);
  EXPECT_EQ(by_role.matched_by, "role");
  EXPECT_TRUE(by_role.note.empty()) << "neither side has a serial: nothing to disagree about";
  const auto mismatch = match_instrument(*load(kGood).station, "scanner", "MY00000000");
  ASSERT_NE(mismatch.instrument, nullptr);
  EXPECT_EQ(mismatch.matched_by, "role");
  EXPECT_THAT(mismatch.note, HasSubstr("reports serial \"MY00000000\""));
  EXPECT_THAT(mismatch.note, HasSubstr("has serial \"MY59001234\""));
  EXPECT_EQ(match_instrument(f, "positioner", "X").instrument, nullptr);
}

}  // namespace station_file_test

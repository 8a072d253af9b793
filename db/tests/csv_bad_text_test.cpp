// csv_bad_text_test.cpp — the import refuses what is not text, not a file or not physical
// (issue #14, "Bad input still escapes"), naming the line, and stores nothing.
#include "ats/db/csv_import.hpp"
#include "ats/db/database.hpp"

#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace csv_bad_text_test {

using ::testing::HasSubstr;
using namespace ats::db;

constexpr std::string_view kHeader = "device,time_s,temp_c,input_g,output[mA]\n";

std::string issue_text(const CsvCheck& c, std::size_t i = 0) {
  return i < c.issues.size() ? format_csv_issue("f.csv", c.issues[i]) : "(no issue)";
}

/// Imports `text` into a fresh store; returns the result and how many runs the store then holds.
std::pair<CsvImportResult, std::int64_t> import_into_fresh_store(std::string_view text) {
  ats::test::TempDir dir("ats-csv-bad");
  auto db = Database::open(dir / "ats.db");
  if (!db) throw std::runtime_error(db.error().message);
  auto r = import_csv_text(db.value(), text, "f.csv");
  const auto runs = db.value().query_int("SELECT COUNT(*) FROM runs");
  return {r, runs ? *runs : -1};
}

TEST(CsvBadText, AnInvalidUtf8SerialIsRefusedAtItsLineAndNothingIsStored) {
  // Measured before: imported (and committed), then `ats import --json` died in nlohmann.
  const std::string text = std::string(kHeader) + "SN1,0,20,1,1.3\nSN\xFF" "2,0,20,1,1.3\n";
  const auto [r, runs] = import_into_fresh_store(text);
  EXPECT_EQ(r.failure, CsvImportFailure::bad_input);
  EXPECT_EQ(runs, 0);
  ASSERT_EQ(r.check.issue_count, 1u);
  EXPECT_EQ(issue_text(r.check), "f.csv:3: character 3: invalid UTF-8 (byte 0xFF); a CSV file is UTF-8 text "
                                 "without control characters (TAB, LF and CRLF allowed)");
}

TEST(CsvBadText, SerialsThatDifferOnlyAfterANulAreRefused) {
  // Measured before: "A\0B" and "A\0C" were two devices that both showed as "A".
  const std::string text = std::string(kHeader) + std::string("A\0B,0,20,1,1.3\nA\0C,0,20,1,1.3\n", 30);
  const CsvCheck c = check_csv(text);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(c.issue_count, 2u) << "one issue per line holding a NUL";
  EXPECT_THAT(issue_text(c, 0), HasSubstr("f.csv:2: character 2: control character U+0000 (NUL)"));
  EXPECT_THAT(issue_text(c, 1), HasSubstr("f.csv:3: character 2: control character U+0000 (NUL)"));
}

TEST(CsvBadText, AFileOfLatin1IsListedUpToTheCapAndCountedWhole) {
  std::string text(kHeader);
  for (int i = 0; i < 100; ++i) text += "SN\xB0" + std::to_string(i) + ",0,20,1,1.3\n";  // Latin-1 degree sign
  CsvImportOptions o;
  o.max_issues = 5;
  const CsvCheck c = check_csv(text, o);
  EXPECT_EQ(c.issues.size(), 5u);
  EXPECT_EQ(c.issue_count, 100u);
  EXPECT_EQ(c.issues.back().line, 6u);
}

TEST(CsvBadText, ATabInsideASerialIsRefusedButTabsAroundFieldsAreTrimmed) {
  EXPECT_TRUE(check_csv(std::string(kHeader) + "SN1\t,0,20,1,1.3\n").ok());
  const CsvCheck c = check_csv(std::string(kHeader) + "SN\t1,0,20,1,1.3\n");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(issue_text(c), "f.csv:2: column 'device': expected a serial number without control characters, got "
                           "\"SN\\t1\": character 3 is the control character U+0009 (TAB)");
}

TEST(CsvBadText, ATimeBeyondOneYearIsRefused) {
  // Measured before: time_s = 1e300 was imported and ended_at read "-219246529-01-00…".
  const CsvCheck c = check_csv(std::string(kHeader) + "SN1,0,20,1,1.3\nSN1,1e300,20,1,1.3\n");
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(issue_text(c), "f.csv:3: column 'time_s': expected a time in s in [0, 31622400] (366 days), got \"1e300\"");
  EXPECT_TRUE(check_csv(std::string(kHeader) + "SN1,0,20,1,1.3\nSN1,31622400,20,1,1.3\n").ok()) << "366 days is fine";
}

TEST(CsvBadText, AStartDateOutsideTheYears1970To2999IsRefused) {
  for (const char* date : {"1969-12-31T23:59:59Z", "3000-01-01T00:00:00Z"}) {
    const CsvCheck c = check_csv("# started_at: " + std::string(date) + "\n" + std::string(kHeader) + "SN1,0,20,1,1.3\n");
    ASSERT_FALSE(c.ok()) << date;
    EXPECT_THAT(issue_text(c), HasSubstr("f.csv:1: started_at: expected a date in the years 1970..2999")) << date;
  }
}

TEST(CsvBadText, ControlCharactersInMetadataAndOptionsAreRefused) {
  CsvCheck c = check_csv("# station: ST\t1\n" + std::string(kHeader) + "SN1,0,20,1,1.3\n");
  ASSERT_FALSE(c.ok());
  EXPECT_THAT(issue_text(c), HasSubstr("f.csv:1: metadata key 'station': expected one line without control"));
  CsvImportOptions o;
  o.lot = "L\x1b[31m";
  c = check_csv(std::string(kHeader) + "SN1,0,20,1,1.3\n", o);
  ASSERT_FALSE(c.ok());
  EXPECT_EQ(issue_text(c), "f.csv: --lot: expected one line without control characters: character 2 is the "
                           "control character U+001B (ESC)");
}

TEST(CsvBadText, WindowsLineEndsAndAByteOrderMarkStayAccepted) {
  const CsvCheck c = check_csv("\xEF\xBB\xBF# station: Zürich\r\ndevice,time_s,temp_c,input_g,output[mA]\r\nSN1,0,20,1,1.3\r\n");
  EXPECT_TRUE(c.ok()) << issue_text(c);
  EXPECT_EQ(c.station, "Zürich");
}

TEST(CsvBadText, OnlyRegularFilesAreRead) {
  ats::test::TempDir dir("ats-csv-bad");
  auto db = Database::open(dir / "ats.db");
  ASSERT_TRUE(db) << db.error().message;
  for (const auto& [path, why] : {std::pair<std::filesystem::path, std::string>{"/dev/zero", "is a character device"},
                                  {dir.path(), "is a directory"}}) {
    const auto r = import_csv(db.value(), path);
    EXPECT_EQ(r.failure, CsvImportFailure::unreadable) << path;
    EXPECT_THAT(issue_text(r.check), HasSubstr(why));
  }
}

}  // namespace csv_bad_text_test

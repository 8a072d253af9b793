// register_map_bad_input_test.cpp — a register map whose values its registers cannot hold,
// or that is not text or not a file, is refused with file:line (issue #14).
#include "ats/thermal/register_map.hpp"

#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace register_map_bad_input_test {

using ::testing::HasSubstr;
using namespace ats::thermal;

std::string watlow_f4() { return ats::test::read_file(ats::test::fixture("thermal/register-maps/watlow-f4.toml")); }

std::string edited(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("map has no '" + from + "'");
  return text.replace(at, from.size(), to);
}

std::string error_of(const std::string& text) {
  const auto r = parse_register_map(text, "m.toml");
  return r ? "(accepted)" : r.error().message;
}

TEST(RegisterMapBadInput, ARunValueTheRunRegisterCannotHoldIsRefused) {
  // Measured before: run_value = 65536 on a uint16 register passed; start() would fail at the chamber.
  EXPECT_EQ(error_of(edited(watlow_f4(), "run_value = 1", "run_value = 65536")),
            "m.toml:44: run.run_value: expected an integer the run register's encoding uint16 holds (0..65535), "
            "got 65536");
  EXPECT_THAT(error_of(edited(watlow_f4(), "stop_value = 0", "stop_value = -1")),
              HasSubstr("run.stop_value: expected an integer the run register's encoding uint16 holds (0..65535), got -1"));
  const std::string int16 = edited(watlow_f4(), "encoding = \"uint16\"", "encoding = \"int16\"");
  EXPECT_THAT(error_of(edited(int16, "run_value = 1", "run_value = 32768")), HasSubstr("int16 holds (-32768..32767)"));
  EXPECT_EQ(error_of(edited(int16, "stop_value = 0", "stop_value = -32768")), "(accepted)");
  EXPECT_EQ(error_of(edited(watlow_f4(), "run_value = 1", "run_value = 65535")), "(accepted)");
}

TEST(RegisterMapBadInput, ControlCharactersInStringsAndBytesThatAreNotTextAreRefused) {
  EXPECT_EQ(error_of(edited(watlow_f4(), "model = \"Watlow Series F4\"", "model = \"Watlow\\u0000F4\"")),
            "m.toml:14: controller.model: expected one line without control characters: character 7 is the "
            "control character U+0000 (NUL)");
  EXPECT_EQ(error_of(edited(watlow_f4(), "# Watlow Series F4", "# Watlow S\xE9ries F4")),
            "m.toml:1:11: invalid UTF-8 (byte 0xE9); a register map is UTF-8 text without control characters");
}

TEST(RegisterMapBadInput, ATomlErrorIsOneLine) {
  const std::string msg = error_of(edited(watlow_f4(), "\nverified = false", "\nverified = fals"));
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  EXPECT_THAT(msg, HasSubstr("m.toml:16: Error while parsing boolean: expected 'false', saw 'fals\\n'"));
}

TEST(RegisterMapBadInput, OnlyARegularFileIsRead) {
  ats::test::TempDir dir("ats-map-bad");
  for (const auto& [path, why] : {std::pair<std::string, std::string>{"/dev/zero", "is a character device"},
                                  {dir.path().string(), "is a directory"}}) {
    const auto r = load_register_map(path);
    ASSERT_FALSE(r) << path;
    EXPECT_EQ(r.error().message, path + ": cannot read register map file: " + why + ", not a regular file");
  }
}

}  // namespace register_map_bad_input_test

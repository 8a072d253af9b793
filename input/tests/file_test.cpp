// file_test.cpp — only regular files below the limit are read (file.hpp).
#include "ats/input/file.hpp"

#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>

namespace file_test {

using ats::input::InputErrorCode;
using ats::input::read_regular_file;
using ats::input::read_text_file;

TEST(ReadFile, ARegularFileBelowTheLimitIsReadWhole) {
  ats::test::TempDir dir("ats-input");
  ats::test::write_file(dir / "a.toml", std::string("x = 1\n\0\xFF", 8));
  const auto bytes = read_regular_file(dir / "a.toml", 8);
  ASSERT_TRUE(bytes) << bytes.error().message;
  EXPECT_EQ(*bytes, std::string("x = 1\n\0\xFF", 8)) << "binary reads keep every byte";
}

TEST(ReadFile, AFileAboveTheLimitIsRefusedWithItsSize) {
  ats::test::TempDir dir("ats-input");
  ats::test::write_file(dir / "big.csv", std::string(1025, 'x'));
  const auto r = read_regular_file(dir / "big.csv", 1024);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, InputErrorCode::too_large);
  EXPECT_EQ(r.error().message, "1025 bytes, more than the limit of 1 KiB");
}

TEST(ReadFile, DevZeroIsRefusedAtOnceInsteadOfReadForever) {
  const auto start = std::chrono::steady_clock::now();
  const auto r = read_regular_file("/dev/zero", ats::input::kMaxConfigFileBytes);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, InputErrorCode::not_regular);
  EXPECT_EQ(r.error().message, "is a character device, not a regular file");
  // Generous bound: refusing is one open + fstat; reading 1 MiB of zeros would also be
  // fast, so the check that matters is the code above — this only catches a hang.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST(ReadFile, DirectoriesFifosAndSocketsAreNamedForWhatTheyAre) {
  ats::test::TempDir dir("ats-input");
  auto r = read_regular_file(dir.path(), 100);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "is a directory, not a regular file");

  // A FIFO without a writer: a blocking open would hang here forever.
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  r = read_regular_file(dir / "fifo", 100);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "is a FIFO (named pipe), not a regular file");

  // A symbolic link to a device is the device.
  std::filesystem::create_symlink("/dev/zero", dir / "plan.toml");
  r = read_regular_file(dir / "plan.toml", 100);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, InputErrorCode::not_regular);
}

TEST(ReadFile, AMissingFileIsNotFound) {
  ats::test::TempDir dir("ats-input");
  for (const auto& p : {dir / "none.csv", dir / "no-dir" / "x.csv"}) {
    const auto r = read_regular_file(p, 100);
    ASSERT_FALSE(r);
    EXPECT_EQ(r.error().code, InputErrorCode::not_found);
    EXPECT_EQ(ats::input::format_input_error(p, r.error()), p.string() + ": no such file");
  }
}

TEST(ReadTextFile, ABadByteIsReportedWithLineAndColumn) {
  ats::test::TempDir dir("ats-input");
  ats::test::write_file(dir / "p.toml", "a = 1\nserial = \"A\xFF\"\n");
  const auto r = read_text_file(dir / "p.toml", 1024);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, InputErrorCode::bad_text);
  EXPECT_EQ(ats::input::format_input_error(dir / "p.toml", r.error()),
            (dir / "p.toml").string() +
                ":2:12: invalid UTF-8 (byte 0xFF); expected UTF-8 text without control characters");
}

}  // namespace file_test

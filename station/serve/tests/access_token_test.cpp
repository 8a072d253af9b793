// The token file beside the database: made once with owner-only permissions, reused,
// refused when others could read it or when it is not a token.
#include "ats/station/serve/access_token.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

namespace ats::station::serve {
namespace access_token_test {

unsigned mode_of(const std::filesystem::path& p) {
  struct stat st{};
  EXPECT_EQ(::stat(p.c_str(), &st), 0) << p;
  return st.st_mode & 0777;
}

TEST(AccessToken, TheStateFolderIsBesideTheDatabase) {
  EXPECT_EQ(state_dir_for("/data/station/ats.db"), std::filesystem::path("/data/station/ats-serve"));
}

TEST(AccessToken, IsMadeOwnerOnlyAndReusedOnTheNextStart) {
  test::TempDir dir("ats-token");
  const auto state = dir.path() / "ats-serve";
  ASSERT_TRUE(ensure_private_dir(state));
  EXPECT_EQ(mode_of(state), 0700u);
  const auto file = state / "token";
  auto first = load_or_create_token(file);
  ASSERT_TRUE(first) << first.error().message;
  EXPECT_EQ(first.value().size(), 32u);
  EXPECT_EQ(first.value().find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_EQ(mode_of(file), 0600u);
  auto again = load_or_create_token(file);
  ASSERT_TRUE(again);
  EXPECT_EQ(again.value(), first.value());
}

TEST(AccessToken, AFileOthersCanReadIsRefusedWithTheFix) {
  test::TempDir dir("ats-token");
  const auto file = dir.path() / "token";
  ASSERT_TRUE(load_or_create_token(file));
  ::chmod(file.c_str(), 0644);
  auto r = load_or_create_token(file);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("chmod 600 " + file.string()), std::string::npos) << r.error().message;
}

TEST(AccessToken, AFileThatIsNotATokenIsRefused) {
  test::TempDir dir("ats-token");
  const auto file = dir.path() / "token";
  test::write_file(file, "not-a-token\n");
  ::chmod(file.c_str(), 0600);
  auto r = load_or_create_token(file);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("expected 32 lowercase hex digits"), std::string::npos) << r.error().message;
}

TEST(AccessToken, MatchesOnlyTheWholeToken) {
  const std::string t = "0123456789abcdef0123456789abcdef";
  EXPECT_TRUE(token_matches(t, t));
  EXPECT_FALSE(token_matches(t, t.substr(0, 31)));
  EXPECT_FALSE(token_matches(t, t + "0"));
  EXPECT_FALSE(token_matches(t, "1123456789abcdef0123456789abcdef"));
  EXPECT_FALSE(token_matches("", ""));
}

}  // namespace access_token_test
}  // namespace ats::station::serve

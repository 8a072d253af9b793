// names_test.cpp — the one wording of "not found" and the "did you mean" suggestions.
#include "ats/db/names.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/trend.hpp"
#include "store_fixture.hpp"

#include <gtest/gtest.h>

namespace ats::db {
namespace names_test {

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndSwapsIgnoringCase) {
  EXPECT_EQ(edit_distance("report", "report"), 0u);
  EXPECT_EQ(edit_distance("reprot", "report"), 1u);   // one swap of neighbours
  EXPECT_EQ(edit_distance("--devcie", "--device"), 1u);
  EXPECT_EQ(edit_distance("SN-009", "SN-0009"), 1u);  // one insertion
  EXPECT_EQ(edit_distance("sn-0009", "SN-0009"), 0u);
  EXPECT_EQ(edit_distance("fit", "export"), 5u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(ClosestNames, KeepsOnlyTheNearestNamesWithinAThirdOfTheWord) {
  const std::vector<std::string> commands{"run", "rig", "report", "export", "trend", "trend-gen", "fit"};
  EXPECT_EQ(closest_names("reprot", commands), (std::vector<std::string>{"report"}));
  EXPECT_EQ(closest_names("trnd", commands), (std::vector<std::string>{"trend"}));
  EXPECT_EQ(closest_names("ru", commands), (std::vector<std::string>{"run"}));
  EXPECT_TRUE(closest_names("calibrate", commands).empty());  // nothing within max(1, 9/3) edits
  // ties at the smallest distance all come, in candidate order; farther ones do not
  const std::vector<std::string> serials{"TG-0001", "TG-0002", "TG-0011", "TG-0101"};
  EXPECT_EQ(closest_names("TG-001", serials), (std::vector<std::string>{"TG-0001", "TG-0011", "TG-0101"}));
  EXPECT_EQ(closest_names("TG-0001", serials), (std::vector<std::string>{"TG-0001"}));
}

class NamesStore : public testing::StoreFixture {
 protected:
  void fill() override {
    for (const char* serial : {"SN-0009", "SN-0019", "QA-1234"}) {
      DeviceInfo info;
      info.serial = serial;
      info.lot = "LOT-7";
      ASSERT_TRUE(upsert_device(*db_, info));
    }
  }
};

TEST_F(NamesStore, AnUnknownSerialIsNotFoundWithTheStoredSerialsThatAreClose) {
  auto r = find_device(*db_, "SN-009");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_EQ(r.error().message, "device 'SN-009' not found in " + store_path().string() +
                                   "; did you mean 'SN-0009', 'SN-0019'?");
}

TEST_F(NamesStore, ANameFarFromEveryStoredOneGetsNoSuggestion) {
  auto r = find_device(*db_, "XYZ-77777");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "device 'XYZ-77777' not found in " + store_path().string());
}

TEST_F(NamesStore, AnUnknownRunSaysWhichRunsTheStoreHolds) {
  auto r = find_run(*db_, 99);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::not_found);
  EXPECT_EQ(r.error().message, "run 99 not found in " + store_path().string() + " (it holds no runs)");
}

TEST_F(NamesStore, TrendQueriesUseTheSameWordingForLots) {
  TrendQuery q;
  q.scope = TrendScope::lot;
  q.key = "LOT7";
  q.parameter = "bias_tref_g";
  auto r = parameter_series(*db_, q);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().message, "lot 'LOT7' not found in " + store_path().string() + "; did you mean 'LOT-7'?");
}

}  // namespace names_test
}  // namespace ats::db

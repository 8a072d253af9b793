// fits_lineage_test.cpp — schema v5: a fit's request key, its incomplete mark and calibrated
// range, and each device's current fit (pinned, else the newest full-range complete fit).
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "store_fixture.hpp"

#include <gtest/gtest.h>

namespace ats::db {
namespace fits_lineage_test {


/// A fit document with only the calibrated range the rule looks at.
std::string range_json(double lo_c, double hi_c) {
  return R"({"temp_range_c": [)" + std::to_string(lo_c) + ", " + std::to_string(hi_c) + "]}";
}

class FitLineage : public testing::StoreFixture {
 protected:
  void fill() override {
    device_ = upsert_device(db(), {"SN-L", "QA", "LOT-1"}).value();
    other_ = upsert_device(db(), {"SN-O", "QA", "LOT-1"}).value();
    run_ = create_run(db(), NewRun{}).value().id;
  }

  RowId fit(RowId device, double lo_c, double hi_c, bool incomplete = false, const std::string& key = "") {
    NewFit nf;
    nf.model = "m";
    nf.result_json = range_json(lo_c, hi_c);
    nf.device_id = device;
    nf.request_key = key;
    nf.incomplete = incomplete;
    const RowId runs[] = {run_};
    auto id = insert_fit(db(), nf, runs);
    EXPECT_TRUE(id) << (id ? "" : id.error().message);
    return id ? id.value() : 0;
  }
  RowId current(RowId device) {
    auto c = current_fit(db(), device);
    EXPECT_TRUE(c) << (c ? "" : c.error().message);
    return c && c.value() ? c.value()->fit.id : 0;
  }

  RowId device_ = 0, other_ = 0, run_ = 0;
};

TEST_F(FitLineage, TheRangeAndTheMarkAreStoredWithTheFit) {
  const RowId id = fit(device_, -39.6, 70.2, true, R"({"runs":[1]})");
  const auto rec = find_fit(db(), id).value();
  EXPECT_EQ(rec.temp_min_c, std::optional<double>(-39.6));
  EXPECT_EQ(rec.temp_max_c, std::optional<double>(70.2));
  EXPECT_TRUE(rec.incomplete);
  EXPECT_EQ(rec.request_key, R"({"runs":[1]})");
  EXPECT_FALSE(fits_for_device(db(), device_).value().front().request_key.empty());
}

TEST_F(FitLineage, TheNewestFullRangeCompleteFitIsCurrentNotTheNewestFit) {
  // GIVEN a full-range fit, then a half-range one (an aborted run's range, but stored
  // complete), then an incomplete full-range one
  const RowId full = fit(device_, -39.6, 70.2);
  fit(device_, 17.5, 74.9);
  fit(device_, -40.0, 70.0, /*incomplete=*/true);
  // THEN the current fit is the full-range complete one
  EXPECT_EQ(current(device_), full);
  auto c = current_fit(db(), device_).value();
  EXPECT_FALSE(c->pinned);
  // a newer full-range complete fit (a tenth of a degree narrower: the same profile) takes over
  const RowId newer = fit(device_, -39.5, 70.1);
  EXPECT_EQ(current(device_), newer);
  // and another device's fits do not count
  fit(other_, -60.0, 90.0);
  EXPECT_EQ(current(device_), newer);
}

TEST_F(FitLineage, APinnedFitIsCurrentUntilUnpinnedWhateverItsRange) {
  const RowId half = fit(device_, 17.5, 74.9);
  const RowId full = fit(device_, -39.6, 70.2);
  EXPECT_EQ(current(device_), full);
  ASSERT_TRUE(pin_fit(db(), half, "alice"));
  EXPECT_EQ(current(device_), half);
  const auto c = current_fit(db(), device_).value();
  EXPECT_TRUE(c->pinned);
  EXPECT_EQ(c->pinned_by, "alice");
  EXPECT_FALSE(c->pinned_at_utc.empty());
  fit(device_, -40.0, 70.0);  // a newer fit does not displace the pin
  EXPECT_EQ(current(device_), half);
  ASSERT_TRUE(pin_fit(db(), full, "bob"));  // pinning again replaces the pin
  EXPECT_EQ(current(device_), full);
  EXPECT_TRUE(unpin_fit(db(), device_).value());
  EXPECT_FALSE(unpin_fit(db(), device_).value());  // nothing left to remove
  EXPECT_NE(current(device_), half);
  EXPECT_EQ(pin_fit(db(), 999, "x").error().code, ErrorCode::not_found);
}

TEST_F(FitLineage, ADeviceWithOnlyIncompleteFitsHasNoCurrentFitUnlessOneIsPinned) {
  const RowId id = fit(device_, -40.0, 70.0, true);
  EXPECT_FALSE(current_fit(db(), device_).value().has_value());
  ASSERT_TRUE(pin_fit(db(), id, "carol"));
  EXPECT_EQ(current(device_), id);
}

TEST_F(FitLineage, AStoredRequestIsFoundByItsKeyForItsDeviceOnly) {
  const RowId a = fit(device_, -40.0, 70.0, false, "key-1");
  fit(device_, -40.0, 70.0, false, "key-2");
  EXPECT_EQ(find_fit_by_request(db(), device_, "key-1").value()->id, a);
  EXPECT_FALSE(find_fit_by_request(db(), other_, "key-1").value().has_value());
  EXPECT_FALSE(find_fit_by_request(db(), device_, "key-3").value().has_value());
  EXPECT_FALSE(find_fit_by_request(db(), device_, "").value().has_value());  // no key: never the same
}

}  // namespace fits_lineage_test
}  // namespace ats::db

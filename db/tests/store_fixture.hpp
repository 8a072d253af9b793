// store_fixture.hpp — the fixture of the db tests that work on one fresh store.
#pragma once

#include "ats/db/database.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <utility>

namespace ats::db::testing {

/// A temporary folder and a fresh, migrated store `ats.db` in it, opened by SetUp,
/// which then calls fill(): the rows a fixture starts its tests with (none here).
class StoreFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    auto opened = Database::open(store_path());
    ASSERT_TRUE(opened) << opened.error().message;
    db_.emplace(std::move(opened.value()));
    fill();
  }
  virtual void fill() {}
  Database& db() { return *db_; }
  std::filesystem::path store_path() const { return dir_ / "ats.db"; }

  test::TempDir dir_;
  std::optional<Database> db_;
};

}  // namespace ats::db::testing

// sync_spec_test.cpp — the sync's table/column list covers the station schema: every
// table and column of a store at kSchemaVersion is carried or listed as not carried with
// a reason, and every carried column exists in the central schema. A column another
// change adds to the station schema fails here until it has its one line.
#include "ats/db/central/sync_spec.hpp"
#include "central_fixture.hpp"

#include <gtest/gtest.h>

#include <set>

namespace ats::db::central {
namespace sync_spec_test {

std::set<std::string> carried(std::string_view table) {
  std::set<std::string> out;
  for (const auto& t : sync_tables())
    if (t.name == table)
      for (const auto& c : t.columns) out.insert(std::string(c.name));
  return out;
}

bool listed(std::string_view table, std::string_view column) {
  for (const auto& n : not_carried())
    if (n.table == table && (n.column == column || n.column == "*")) return !n.reason.empty();
  return false;
}

TEST(SyncSpec, EveryStationTableAndColumnIsCarriedOrSaysWhyNot) {
  test::TempDir dir("ats-spec");
  auto db = Database::open(dir / "s.db");
  ASSERT_TRUE(db) << db.error().message;
  auto tables = Statement::prepare(db.value(), "SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  std::vector<std::string> names;
  while (tables.value().step_row()) names.push_back(tables.value().column_text(0));
  ASSERT_GT(names.size(), 10u);
  for (const auto& t : names) {
    const auto mine = carried(t);
    if (mine.empty()) {
      EXPECT_TRUE(listed(t, "*")) << "station table " << t << " is neither synced (sync_spec.cpp) nor in not_carried()";
      continue;
    }
    auto cols = Statement::prepare(db.value(), "SELECT name FROM pragma_table_info('" + t + "')");
    while (cols.value().step_row()) {
      const std::string c = cols.value().column_text(0);
      EXPECT_TRUE(mine.contains(c) || listed(t, c))
          << "column " << t << "." << c << " is neither carried (sync_spec.cpp) nor in not_carried()";
    }
    for (const auto& c : mine) {
      auto has = Statement::prepare(db.value(), "SELECT count(*) FROM pragma_table_info('" + t + "') WHERE name = '" + c + "'");
      ASSERT_TRUE(has.value().step_row());
      EXPECT_EQ(has.value().column_int(0), 1) << "carried column " << t << "." << c << " is not in the station schema";
    }
  }
}

TEST(SyncSpec, EveryCarriedColumnExistsInTheCentralSchema) {
  testing::CentralDb central;
  for (const auto& t : sync_tables())
    for (const auto& c : t.columns)
      EXPECT_EQ(central.text("SELECT count(*) FROM information_schema.columns WHERE table_schema = 'public' AND "
                             "table_name = '" + std::string(t.name) + "' AND column_name = '" + std::string(c.name) + "'"),
                "1")
          << t.name << "." << c.name;
}

TEST(SyncSpec, EveryStationViewExistsCentrallyWithTheSameColumns) {
  test::TempDir dir("ats-spec");
  auto db = Database::open(dir / "s.db");
  ASSERT_TRUE(db);
  testing::CentralDb central;
  auto views = Statement::prepare(db.value(), "SELECT name FROM sqlite_master WHERE type = 'view' ORDER BY name");
  int n = 0;
  while (views.value().step_row()) {
    const std::string v = views.value().column_text(0);
    ++n;
    std::string local;
    auto cols = Statement::prepare(db.value(), "SELECT name FROM pragma_table_info('" + v + "')");
    while (cols.value().step_row()) local += (local.empty() ? "" : ",") + cols.value().column_text(0);
    EXPECT_EQ(central.text("SELECT string_agg(column_name, ',' ORDER BY ordinal_position) FROM information_schema.columns "
                           "WHERE table_name = '" + v + "'"),
              local)
        << "view " << v;
  }
  EXPECT_GT(n, 0) << "the station schema has views";
}

}  // namespace sync_spec_test
}  // namespace ats::db::central

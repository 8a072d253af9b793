// bind_all_test.cpp — bind_all puts each value at its position, by the type's bind (bind_all.hpp).
#include "ats/db/bind_all.hpp"

#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>

namespace bind_all_test {

using ats::db::bind_all;
using ats::db::Database;
using ats::db::Statement;

TEST(BindAll, EachValueIsBoundToItsPositionWithItsType) {
  ats::test::TempDir dir;
  auto db = Database::open(dir / "ats.db").value();
  auto st = Statement::prepare(db, "SELECT ?1, ?2, ?3, typeof(?4), ?5, typeof(?6)").value();
  const std::string serial = "SN-7";
  bind_all(st, std::int64_t{42}, serial, 2.5, std::optional<double>{}, "lit", 3);
  ASSERT_TRUE(st.step_row()) << st.status().error().message;
  EXPECT_EQ(st.column_int(0), 42);
  EXPECT_EQ(st.column_text(1), "SN-7");
  EXPECT_EQ(st.column_double(2), 2.5) << "a double is bound as REAL, exactly";
  EXPECT_EQ(st.column_text(3), "null") << "an empty optional is bound as NULL";
  EXPECT_EQ(st.column_text(4), "lit");
  EXPECT_EQ(st.column_text(5), "integer");
}

}  // namespace bind_all_test

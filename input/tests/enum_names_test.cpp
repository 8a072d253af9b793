// enum_names_test.cpp — one {value, name} table read both ways (enum_names.hpp).
#include "ats/input/enum_names.hpp"

#include <gtest/gtest.h>

namespace enum_names_test {

using ats::input::EnumNames;
using ats::input::name_of;
using ats::input::value_named;

enum class Valve { open, closed, stuck };

// `stuck` is left out on purpose: a value the table does not list.
constexpr EnumNames<Valve, 2> kValve{{{Valve::open, "open"}, {Valve::closed, "closed"}}};

TEST(EnumNames, EveryListedValueRoundTripsThroughItsName) {
  for (const auto& [v, name] : kValve) {
    EXPECT_EQ(name_of(kValve, v, "?"), name);
    EXPECT_EQ(value_named(kValve, name), v) << name;
  }
}

TEST(EnumNames, AValueTheTableDoesNotListGivesTheFallback) {
  EXPECT_EQ(name_of(kValve, Valve::stuck, "?"), "?");
  static_assert(name_of(kValve, Valve::closed, "?") == "closed", "usable in constant expressions");
}

TEST(EnumNames, ANameIsMatchedExactlyOrNotAtAll) {
  EXPECT_EQ(value_named(kValve, "Open"), std::nullopt) << "case counts";
  EXPECT_EQ(value_named(kValve, "open "), std::nullopt) << "no trimming";
  EXPECT_EQ(value_named(kValve, ""), std::nullopt);
}

}  // namespace enum_names_test

// number_text_test.cpp — numbers in messages are printf's text.
#include "ats/input/number_text.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace ats::input {
namespace number_text_test {

TEST(NumberText, WritesTheNumberAsPrintfDoesWithTheTextAroundIt) {
  EXPECT_EQ(number_text("%.4g", 1.0 / 3.0), "0.3333");
  EXPECT_EQ(number_text("%g", 1e-7), "1e-07");
  EXPECT_EQ(number_text("%.10g", 2.5), "2.5");
  EXPECT_EQ(number_text("%.1f s", 12.34), "12.3 s");
  EXPECT_EQ(number_text("%+.6g °C", 20.0), "+20 °C");
  EXPECT_EQ(number_text("%g", std::nan("")), "nan");
}

TEST(NumberText, KeepsSeventeenSignificantDigitsWhenAsked) {
  // %.17g is the shortest width that gives back every double exactly.
  const double v = 0.1;
  EXPECT_EQ(std::stod(number_text("%.17g", v)), v);
  EXPECT_EQ(number_text("%.17g", v), "0.10000000000000001");
}

}  // namespace number_text_test
}  // namespace ats::input

// display_units_test.cpp — one set of display units, and digits that follow σ.
#include "ats/reports/display_units.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ats::reports {
namespace {

// Display factors are exact powers of ten; products of decimal inputs agree to rounding.
constexpr double kFactorTol = 1e-9;

TEST(DisplayUnit, StoredUnitsReadAsMicrogPpmAndDegrees) {
  EXPECT_EQ(display_unit("g").unit, "µg");
  EXPECT_EQ(display_unit("g").scale, 1e6);
  EXPECT_EQ(display_unit("g/degC").unit, "µg/°C");
  EXPECT_EQ(display_unit("g/degC^2").unit, "µg/°C²");
  EXPECT_EQ(display_unit("g/°C^3").unit, "µg/°C³");
  EXPECT_EQ(display_unit("1/degC").unit, "ppm/°C");
  EXPECT_EQ(display_unit("1/degC^2").unit, "ppm/°C²");
  EXPECT_EQ(display_unit("1/degC").scale, 1e6);
  EXPECT_EQ(display_unit("g/g^2").unit, "µg/g²");
  EXPECT_EQ(display_unit("rad").unit, "µrad");
  EXPECT_EQ(display_unit("degC").unit, "°C");
  EXPECT_EQ(display_unit("ug").unit, "µg");
  EXPECT_EQ(display_unit("ug").scale, 1.0);
  EXPECT_EQ(display_unit("s").unit, "s");
  EXPECT_EQ(display_unit("mA/g").unit, "mA/g");  // absolute scale factor: only relative to a reference
  EXPECT_EQ(display_unit("mA/g").scale, 1.0);
}

TEST(DisplayUnit, OnlyAnAbsoluteScaleFactorIsAScaleFactorUnit) {
  EXPECT_TRUE(is_scale_factor_unit("mA/g"));
  EXPECT_TRUE(is_scale_factor_unit("V/g"));
  EXPECT_FALSE(is_scale_factor_unit("g/g^2"));
  EXPECT_FALSE(is_scale_factor_unit("g"));
  EXPECT_FALSE(is_scale_factor_unit("1/degC"));
}

TEST(SigmaDigits, SigmaGetsTwoSignificantDigitsAndTheValueTheSameDecimalPlace) {
  EXPECT_EQ(decimals_for_sigma(0.42), 2);
  EXPECT_EQ(decimals_for_sigma(15.0), 0);
  EXPECT_EQ(decimals_for_sigma(2.0), 1);
  EXPECT_EQ(decimals_for_sigma(3e-7), 8);
  EXPECT_EQ(decimals_for_sigma(0.0), std::nullopt);
  EXPECT_EQ(decimals_for_sigma(NAN), std::nullopt);
  EXPECT_EQ(format_with_sigma(12.3456, 0.42), "12.35 ± 0.42");
  EXPECT_EQ(format_with_sigma(-625.54, 15.04), "-626 ± 15");
  EXPECT_EQ(format_with_sigma(1.26345213, 3e-7), "1.26345213 ± 0.00000030");
  EXPECT_EQ(format_with_sigma(1234.5678, std::nullopt), "1235");
  EXPECT_EQ(format_like_sigma(-0.004, 1.5), "0.0");  // a rounded zero has no sign
  EXPECT_EQ(format_fixed(NAN, 2), "\u2014");
  EXPECT_EQ(format_plain(16897.3, 3), "16897");  // no exponent for people
  EXPECT_EQ(format_plain(9.304, 3), "9.3");
  EXPECT_EQ(format_plain(0.000123, 2), "0.00012");
}

TEST(CoefficientDisplay, ShowsDisplayUnitsWithSignAndSigma) {
  const fit::Coefficient b1{"b1", "g/degC", fit::TermStatus::estimated, 2.0123e-5, 6.1e-9, ""};
  EXPECT_EQ(coefficient_display(b1), "+20.1230 ± 0.0061 µg/°C");
  const fit::Coefficient s1{"s1", "1/degC", fit::TermStatus::estimated, -1.5e-4, 2e-7, ""};
  EXPECT_EQ(coefficient_display(s1), "-150.00 ± 0.20 ppm/°C");
  const fit::Coefficient k1{"K1_ref", "mA/g", fit::TermStatus::estimated, 1.3, 3e-7, ""};
  EXPECT_EQ(coefficient_display(k1), "1.30000000 ± 0.00000030 mA/g");
  const fit::Coefficient k2{"K2", "g/g^2", fit::TermStatus::undetermined, std::nullopt, std::nullopt, "2 orientations"};
  EXPECT_EQ(coefficient_display(k2), "undetermined: 2 orientations");
}

TEST(ParameterDisplay, TitlesAndUnitsOfTheStoredParameters) {
  EXPECT_EQ(parameter_display("bias_tref_g", "g").title, "bias at T_ref");
  EXPECT_EQ(parameter_display("bias_tref_g", "g").unit, "µg");
  EXPECT_EQ(parameter_display("bias_b1_g_per_c", "g/degC").title, "bias TC b1");
  EXPECT_EQ(parameter_display("sf_s2_per_c2", "1/degC^2").unit, "ppm/°C²");
  const ParameterDisplay sf = parameter_display("sf_tref", "mA/g");
  EXPECT_TRUE(sf.relative);
  EXPECT_EQ(sf.unit, "ppm");
  EXPECT_EQ(parameter_display("my_param", "s").title, "my_param");
}

TEST(SeriesDisplay, AScaleFactorReadsInPpmOfItsReferenceAndAbsoluteValuesAreScaled) {
  // GIVEN a scale factor of 1.2634 mA/g with a 1.2634e-6 mA/g (1 ppm) change
  const ParameterDisplay sf = parameter_display("sf_tref", "mA/g");
  const SeriesDisplay values = series_display(sf, 1.2634, "mA/g", false);
  EXPECT_NEAR(values.value(1.2634 * (1 + 3e-6)), 3.0, kFactorTol);
  EXPECT_NEAR(values.spread(1.2634e-6), 1.0, kFactorTol);
  EXPECT_EQ(values.note, "ppm of 1.2634 mA/g");
  // centred values are differences already: no offset
  const SeriesDisplay centred = series_display(sf, 1.2634, "mA/g", true);
  EXPECT_NEAR(centred.value(-2.5268e-6), -2.0, kFactorTol);
  const SeriesDisplay bias = series_display(parameter_display("bias_tref_g", "g"), -6e-4, "g", false);
  EXPECT_NEAR(bias.value(-6.25e-4), -625.0, kFactorTol);
  EXPECT_TRUE(bias.note.empty());
}

}  // namespace
}  // namespace ats::reports

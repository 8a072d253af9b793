// to_json: the documented structure (docs/fit-json.md).
#include <gtest/gtest.h>

#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "fit_sim.hpp"

namespace ats::fit {
namespace {

TEST(FitJson, CarriesEveryDocumentedFieldWithValuesAndNullsForUndeterminedTerms) {
  test::Truth tr;
  tr.h_g = 10e-6;
  const auto r = fit_thermal_model(test::simulate(tr, test::Profile{}, 71, "SN-0042"), FitOptions{});
  ASSERT_TRUE(r) << r.error().message;
  const auto j = to_json(r.value());
  for (const char* key : {"device_serial", "output_unit", "t_ref_c", "temp_range_c", "temperature_source",
                          "n_samples", "bias", "scale_factor", "k2", "delta_o", "delta_p", "tau_s",
                          "hysteresis", "order", "residual", "undetermined", "robust", "solver"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["device_serial"], "SN-0042");
  EXPECT_EQ(j["bias"][0]["name"], "b0");
  EXPECT_EQ(j["bias"][0]["unit"], "g");
  EXPECT_EQ(j["bias"][0]["status"], "estimated");
  EXPECT_DOUBLE_EQ(j["bias"][0]["value"].get<double>(), *r.value().bias[0].value);
  EXPECT_DOUBLE_EQ(j["bias"][0]["sigma"].get<double>(), *r.value().bias[0].sigma);
  EXPECT_EQ(j["scale_factor"]["k1_ref"]["unit"], "mA/g");
  EXPECT_TRUE(j["scale_factor"]["determined"].get<bool>());
  EXPECT_EQ(j["k2"]["status"], "undetermined");
  EXPECT_TRUE(j["k2"]["value"].is_null());
  EXPECT_TRUE(j["k2"].contains("reason"));
  EXPECT_EQ(j["tau_s"]["status"], "not_modelled");
  EXPECT_EQ(j["hysteresis"]["h"]["status"], "estimated");
  EXPECT_EQ(j["order"]["method"], "bic");
  EXPECT_EQ(j["order"]["bias_order"].get<int>(), r.value().bias_order);
  EXPECT_GT(j["residual"]["rms_ug"].get<double>(), 0.0);
  EXPECT_FALSE(j["residual"]["bins"].empty());
  EXPECT_GE(j["undetermined"].size(), 3u);  // K2, delta_o, delta_p
  EXPECT_EQ(j["robust"]["loss"], "none");
}

}  // namespace
}  // namespace ats::fit

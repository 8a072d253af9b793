// coeff_from_fit_test.cpp — a real fit on simulated data becomes the coefficient set firmware
// loads, compensating exactly as the fit does; fits that cannot be loaded are refused with the
// reason.
#include "ats/fit/fit_json.hpp"
#include "ats/fit/thermal_fit.hpp"
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_from_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace ats::reports {
namespace coeff_from_fit_test {

// The station's requirement on compensation: firmware and station agree within 1 µg. The two
// evaluate the same doubles (one by Horner's rule, one by explicit powers), so the real
// difference is ~1e-15 g; 1 µg is the requirement, not the expected error.
constexpr double kAgreementG = 1e-6;
constexpr double kSerialNoiseUg = 5.0;  // DOMAIN.md illustrative per-reading noise

// Known truth (DOMAIN.md illustrative magnitudes): K0 = 1 mg + 20 µg/°C − 0.1 µg/°C²,
// K1 = 1.3 mA/g · (1 + 150 ppm/°C · d).
struct Truth {
  double t_ref_c = 25.0;
  double b0 = 1.0e-3, b1 = 20e-6, b2 = -1e-7;
  double k1 = 1.3, s1 = 150e-6;
};

double truth_output(const Truth& tr, double accel_g, double temp_c) {
  const double d = temp_c - tr.t_ref_c;
  return tr.k1 * (1.0 + tr.s1 * d) * (tr.b0 + tr.b1 * d + tr.b2 * d * d + accel_g);
}

/// One thermal cycle read by the device's own sensor: 20 → 70 → −40 → 20 °C at 1 °C/min,
/// a sample every 30 s, a_i alternating over `orientations_g`; or, when `two_soaks`,
/// 100 samples at 0 °C then 100 at 50 °C.
fit::FitDataset simulate(const Truth& tr, std::vector<double> orientations_g, bool two_soaks = false) {
  fit::FitDataset d;
  d.device_serial = "QA-0001";
  d.output_unit = "mA";
  std::mt19937 rng(20261213);
  std::normal_distribution<double> noise(0.0, kSerialNoiseUg * 1e-6);
  std::vector<double> temps;
  if (two_soaks) {
    temps.assign(100, 0.0);
    temps.insert(temps.end(), 100, 50.0);
  } else {
    for (double t = 20.0; t < 70.0; t += 0.5) temps.push_back(t);
    for (double t = 70.0; t > -40.0; t -= 0.5) temps.push_back(t);
    for (double t = -40.0; t <= 20.0; t += 0.5) temps.push_back(t);
  }
  for (std::size_t i = 0; i < temps.size(); ++i) {
    fit::FitSample s;
    s.time_s = 30.0 * static_cast<double>(i);
    s.input_g = orientations_g[i % orientations_g.size()];
    s.device_temp_c = temps[i];
    s.case_temp_c = temps[i];
    s.output = truth_output(tr, s.input_g, temps[i]) + tr.k1 * noise(rng);
    d.samples.push_back(s);
  }
  return d;
}

FitProvenance provenance() {
  FitProvenance p;
  p.fit_id = 12;
  p.fit_guid = "2026-12-13T18:20:00.123Z/1A2B3C4D";
  p.device_serial = "QA-0001";
  p.model = "QPA-14";
  p.created_unix_s = 1797177600;
  return p;
}

const fit::FitResult& two_orientation_fit() {
  static const fit::FitResult fit = [] {
    auto r = fit::fit_thermal_model(simulate(Truth{}, {1.0, -1.0}), fit::with_fixed_orders({}, 2, 1));
    if (!r) throw std::runtime_error(r.error().message);
    return r.value();
  }();
  return fit;
}

TEST(CoeffFromFit, RealFitBecomesASetThatCompensatesLikeTheFitOverAndBeyondTheRange) {
  // GIVEN a fit of simulated ±1 g data over −40..70 °C
  const fit::FitResult& f = two_orientation_fit();
  // WHEN it goes through the stored form (JSON text) and becomes a coefficient set
  const auto stored = nlohmann::json::parse(fit::to_json(f).dump());
  const auto set = coefficient_set_from_fit_json(stored, provenance());
  ASSERT_TRUE(set) << set.error().message;
  const CoefficientSet& s = set.value();
  // THEN firmware's compensation equals the fit's, clipping included, from 10 °C below to 10 °C above
  for (double temp_c = f.temp_min_c - 10.0; temp_c <= f.temp_max_c + 10.0; temp_c += 0.5) {
    for (const double accel_g : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
      const double output = truth_output(Truth{}, accel_g, temp_c);
      const auto ours = compensate(s, output, temp_c);
      ASSERT_TRUE(ours) << ours.error().message;
      const auto theirs = fit::compensate(f, output, temp_c);
      EXPECT_NEAR(ours.value().accel_g, theirs.accel_g, kAgreementG) << "T = " << temp_c << ", a_i = " << accel_g;
      EXPECT_EQ(ours.value().temp_clipped(), theirs.clipped) << "T = " << temp_c;
    }
  }
}

TEST(CoeffFromFit, SetCarriesTheFitsNumbersBitForBitAndTheDatabaseIdentity) {
  const fit::FitResult& f = two_orientation_fit();
  const auto set = coefficient_set_from_fit_json(nlohmann::json::parse(fit::to_json(f).dump()), provenance());
  ASSERT_TRUE(set) << set.error().message;
  const CoefficientSet& s = set.value();
  ASSERT_EQ(s.bias_g.size(), f.bias.size());
  for (std::size_t k = 0; k < f.bias.size(); ++k) EXPECT_EQ(s.bias_g[k], *f.bias[k].value) << "b" << k;
  ASSERT_EQ(s.scale.size(), f.sf.size());
  for (std::size_t k = 0; k < f.sf.size(); ++k) EXPECT_EQ(s.scale[k], *f.sf[k].value) << "s" << k + 1;
  EXPECT_EQ(s.k1_ref, *f.k1_ref.value);
  EXPECT_EQ(s.t_ref_c, f.t_ref_c);
  EXPECT_EQ(s.cal_min_c, f.temp_min_c);
  EXPECT_EQ(s.cal_max_c, f.temp_max_c);
  EXPECT_EQ(s.output_unit, "mA");
  EXPECT_EQ(s.device_serial, "QA-0001");
  EXPECT_EQ(s.model, "QPA-14");
  EXPECT_EQ(s.fit_id, 12u);
  EXPECT_EQ(s.fit_guid, provenance().fit_guid);
  EXPECT_EQ(s.created_unix_s, provenance().created_unix_s);
  // and it encodes to a blob that decodes to the same set
  const auto blob = encode_blob(s);
  ASSERT_TRUE(blob) << blob.error().message;
  const auto back = decode_blob(blob.value());
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back.value(), s);
}

TEST(CoeffFromFit, FitResultInMemoryGivesTheSameSetAsItsStoredJson) {
  const fit::FitResult& f = two_orientation_fit();
  const auto a = coefficient_set_from_fit(f, provenance());
  const auto b = coefficient_set_from_fit_json(nlohmann::json::parse(fit::to_json(f).dump()), provenance());
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a.value(), b.value());
}

TEST(CoeffFromFit, TermsFirmwareDoesNotCompensateDoNotBlockTheExportButAreListed) {
  // ±1 g cannot determine K2 and the misalignments: the fit says so, the export goes ahead.
  const fit::FitResult& f = two_orientation_fit();
  ASSERT_EQ(f.k2.status, fit::TermStatus::undetermined);
  const auto doc = fit::to_json(f);
  EXPECT_TRUE(coefficient_set_from_fit_json(doc, provenance()));
  const auto terms = not_exported_terms(doc, kFormatV2);
  bool k2_listed = false;
  for (const auto& t : terms) k2_listed = k2_listed || t.rfind("K2 undetermined (", 0) == 0;
  EXPECT_TRUE(k2_listed) << "terms listed: " << terms.size();
}

TEST(CoeffFromFit, FitWithAnUndeterminedBiasTermIsRefusedNamingTheTermAndItsReason) {
  // GIVEN a fit of soaks at two temperatures only, with a quadratic bias forced in (fixed
  // order 2): two temperatures cannot separate b2 from b0 and b1
  fit::FitOptions o = fit::with_fixed_orders({}, 2, 0);
  o.hysteresis = false;
  auto r = fit::fit_thermal_model(simulate(Truth{}, {1.0, -1.0}, /*two_soaks=*/true), o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_EQ(r.value().bias.at(2).status, fit::TermStatus::undetermined);
  const std::string reason = r.value().bias.at(2).reason;
  // WHEN converted THEN refused: b2 named with the fit's own reason
  const auto set = coefficient_set_from_fit(r.value(), provenance());
  ASSERT_FALSE(set);
  EXPECT_EQ(set.error().code, FitRefusal::undetermined_term);
  EXPECT_NE(set.error().message.find("b2 is undetermined: " + reason), std::string::npos) << set.error().message;
  EXPECT_EQ(set.error().message.rfind("fit 12 (QA-0001): ", 0), 0u) << set.error().message;
}

TEST(CoeffFromFit, BiasOnlyFitIsRefusedBecauseTheBlobCannotMarkANominalScaleFactor) {
  // GIVEN a device measured horizontal only (a_i = 0), fitted with a nominal K1
  fit::FitOptions o = fit::with_fixed_orders({}, 1, 0);
  o.nominal_k1_per_g = 1.3;
  auto r = fit::fit_thermal_model(simulate(Truth{}, {0.0}), o);
  ASSERT_TRUE(r) << r.error().message;
  ASSERT_FALSE(r.value().scale_factor_determined);
  const auto set = coefficient_set_from_fit(r.value(), provenance());
  ASSERT_FALSE(set);
  EXPECT_EQ(set.error().code, FitRefusal::scale_not_determined);
  EXPECT_NE(set.error().message.find("scale factor not determined: "), std::string::npos) << set.error().message;
  EXPECT_NE(set.error().message.find("nominal K1 1.3 mA/g"), std::string::npos) << set.error().message;
}

TEST(CoeffFromFit, EachKindOfBadFitDocumentIsRefusedWithItsOwnReason) {
  struct Case {
    const char* name;
    void (*edit)(nlohmann::json&);
    FitRefusal code;
    const char* must_mention;
  };
  const Case cases[] = {
      {"missing range", [](nlohmann::json& d) { d.erase("temp_range_c"); }, FitRefusal::bad_fit_json,
       "\"temp_range_c\""},
      {"range of one number", [](nlohmann::json& d) { d["temp_range_c"] = {1.0}; }, FitRefusal::bad_fit_json,
       "\"temp_range_c\""},
      {"k1 not an object", [](nlohmann::json& d) { d["scale_factor"]["k1_ref"] = 1.3; }, FitRefusal::bad_fit_json,
       "\"scale_factor.k1_ref\""},
      {"bias out of order", [](nlohmann::json& d) { std::swap(d["bias"][0], d["bias"][1]); },
       FitRefusal::bad_fit_json, "expected \"b0\""},
      {"other device", [](nlohmann::json& d) { d["device_serial"] = "QA-0002"; }, FitRefusal::serial_mismatch,
       "\"QA-0002\", not \"QA-0001\""},
      {"not converged", [](nlohmann::json& d) { d["solver"]["converged"] = false; }, FitRefusal::not_converged,
       "did not converge"},
      {"undetermined s1",
       [](nlohmann::json& d) {
         d["scale_factor"]["s"][0]["status"] = "undetermined";
         d["scale_factor"]["s"][0]["reason"] = "not separable";
       },
       FitRefusal::undetermined_term, "s1 is undetermined: not separable"},
      {"estimated but null", [](nlohmann::json& d) { d["bias"][0]["value"] = nullptr; }, FitRefusal::non_finite,
       "b0 is estimated but its value is null"},
      {"nine bias terms",
       [](nlohmann::json& d) {
         for (int k = 3; k <= 8; ++k) {
           auto c = d["bias"][2];
           c["name"] = "b" + std::to_string(k);
           d["bias"].push_back(c);
         }
       },
       FitRefusal::order_limit, "9 bias terms"},
      {"empty range", [](nlohmann::json& d) { d["temp_range_c"] = {30.0, 30.0}; }, FitRefusal::invalid_set,
       "cal_min_c"},
  };
  const auto good = fit::to_json(two_orientation_fit());
  for (const Case& c : cases) {
    auto doc = good;
    c.edit(doc);
    const auto set = coefficient_set_from_fit_json(doc, provenance());
    ASSERT_FALSE(set) << c.name;
    EXPECT_EQ(set.error().code, c.code) << c.name << ": " << set.error().message;
    EXPECT_NE(set.error().message.find(c.must_mention), std::string::npos) << c.name << ": " << set.error().message;
  }
}

/// The fits row of two_orientation_fit() as the database holds it, for device 7.
db::FitRecord stored_fit_of_device_7() {
  db::FitRecord rec;
  rec.id = 12;
  rec.result_json = fit::to_json(two_orientation_fit()).dump();
  rec.created_at_utc = "2026-12-13T18:20:00.123Z";
  rec.device_id = 7;
  return rec;
}

TEST(CoeffFromFit, DatabaseRowOfAnotherDeviceOrWithBrokenJsonIsRefused) {
  db::FitRecord rec = stored_fit_of_device_7();
  db::DeviceRecord dev{7, "QA-0001", "QPA-14", std::nullopt, ""};
  const auto ok = coefficient_set_from_fit_record(rec, dev);
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_EQ(ok.value().fit_guid, fit_identity(rec));

  db::DeviceRecord other{8, "QA-0001", "QPA-14", std::nullopt, ""};
  const auto wrong = coefficient_set_from_fit_record(rec, other);
  ASSERT_FALSE(wrong);
  EXPECT_EQ(wrong.error().code, FitRefusal::serial_mismatch);

  rec.created_at_utc = "yesterday";
  const auto undated = coefficient_set_from_fit_record(rec, dev);
  ASSERT_FALSE(undated);
  EXPECT_NE(undated.error().message.find("fits.created_at 'yesterday'"), std::string::npos);
  rec.created_at_utc = "2026-12-13T18:20:00.123Z";

  rec.result_json = "{\"bias\": [";
  const auto broken = coefficient_set_from_fit_record(rec, dev);
  ASSERT_FALSE(broken);
  EXPECT_EQ(broken.error().code, FitRefusal::bad_fit_json);
}

TEST(CoeffFromFit, TheSameStoredFitAlwaysGivesTheSameBytesStampedWithTheFitsTime) {
  db::FitRecord rec = stored_fit_of_device_7();
  const db::DeviceRecord dev{7, "QA-0001", "QPA-14", std::nullopt, ""};
  const auto a = coefficient_set_from_fit_record(rec, dev);
  ASSERT_TRUE(a) << a.error().message;
  EXPECT_EQ(a.value().created_unix_s, 1797186000);  // 2026-12-13T18:20:00Z, fraction dropped
  const auto b = coefficient_set_from_fit_record(rec, dev);
  EXPECT_EQ(encode_blob(a.value()).value(), encode_blob(b.value()).value());
  EXPECT_EQ(unix_seconds_of("2026-12-13T18:20:00Z"), 1797186000);
  EXPECT_FALSE(unix_seconds_of("2026-12-13T18:20:00.Z"));
  EXPECT_FALSE(unix_seconds_of("2026-12-13 18:20:00Z"));
}

TEST(CoeffFromFit, AFitThatFoundHysteresisBecomesAFormat2SetCarryingItUnlessFormat1IsAsked) {
  // GIVEN a stored fit document with h estimated (device sensor: no τ)
  auto doc = fit::to_json(two_orientation_fit());
  doc["hysteresis"]["h"]["status"] = "estimated";
  doc["hysteresis"]["h"]["value"] = 11.5e-6;
  doc["firmware_rate"] = {{"window_s", 90.0}, {"deadband_c_per_min", 0.07}};
  // WHEN converted THEN format 2 with h and the fit's rate settings, τ 0 (the sensor is read)
  const auto v2 = coefficient_set_from_fit_json(doc, provenance());
  ASSERT_TRUE(v2) << v2.error().message;
  EXPECT_EQ(v2.value().format_version, kFormatV2);
  EXPECT_EQ(v2.value().hysteresis_g, 11.5e-6);
  EXPECT_EQ(v2.value().tau_s, 0.0);
  EXPECT_EQ(v2.value().rate_window_s, 90.0);
  EXPECT_EQ(v2.value().rate_deadband_c_per_min, 0.07);
  EXPECT_EQ(compensated_terms(v2.value()), (std::vector<std::string>{"K0", "K1", "h"}));
  // format 1 asked: h is dropped, and listed as not compensated
  FitProvenance p = provenance();
  p.format_version = kFormatV1;
  const auto v1 = coefficient_set_from_fit_json(doc, p);
  ASSERT_TRUE(v1) << v1.error().message;
  EXPECT_EQ(v1.value(), as_format_1(v2.value()));
  const auto dropped = not_exported_terms(doc, kFormatV1);
  EXPECT_NE(std::find(dropped.begin(), dropped.end(), "h estimated"), dropped.end());
  const auto kept = not_exported_terms(doc, kFormatV2);
  EXPECT_EQ(std::find(kept.begin(), kept.end(), "h estimated"), kept.end());
}

TEST(CoeffFromFit, TauTravelsOnlyWithTheLaggedCaseTemperature) {
  auto doc = fit::to_json(two_orientation_fit());
  doc["tau_s"]["status"] = "estimated";
  doc["tau_s"]["value"] = 600.0;
  doc["hysteresis"]["h"]["status"] = "not_modelled";
  doc["hysteresis"]["h"]["value"] = nullptr;
  doc["temperature_source"] = "case_lagged";
  const auto lagged = coefficient_set_from_fit_json(doc, provenance());
  ASSERT_TRUE(lagged) << lagged.error().message;
  EXPECT_EQ(lagged.value().tau_s, 600.0);
  EXPECT_EQ(lagged.value().format_version, kFormatV2);
  doc["temperature_source"] = "device_sensor";  // the sensor is read: firmware must not lag it
  const auto sensor = coefficient_set_from_fit_json(doc, provenance());
  ASSERT_TRUE(sensor) << sensor.error().message;
  EXPECT_EQ(sensor.value().tau_s, 0.0);
  EXPECT_EQ(sensor.value().format_version, kFormatV1);
}

TEST(CoeffFromFit, FitIdentityIsTheFitTimeAndAHashThatChangesWithTheStoredJson) {
  db::FitRecord rec;
  rec.result_json = "{\"a\": 1}";
  rec.created_at_utc = "2026-12-13T18:20:00.123Z";
  const std::string id = fit_identity(rec);
  EXPECT_EQ(id.rfind("2026-12-13T18:20:00.123Z/", 0), 0u) << id;
  EXPECT_EQ(id.size(), rec.created_at_utc.size() + 9);
  rec.result_json = "{\"a\": 2}";
  EXPECT_NE(fit_identity(rec), id);
  rec.created_at_utc = std::string(80, 'x');
  EXPECT_LE(fit_identity(rec).size(), kMaxFitGuidChars);
}

}  // namespace coeff_from_fit_test
}  // namespace ats::reports

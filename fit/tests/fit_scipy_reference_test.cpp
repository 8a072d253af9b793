// The fit against an implementation ATS did not write: fit/tests/scipy_reference_fit.py
// (scipy.optimize.least_squares on the model of docs/fit-json.md, scipy.signal.lsim for the
// lag, finite-difference Jacobians, dense-matrix temperature-noise covariance).
// ~2–4 s each: the reference runs scipy in a child process on 311–621 samples with dense N×N
// matrices; this is the only check of the σ formula against code ATS did not write.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "ats/fit/thermal_fit.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"
#include "fit_sim.hpp"

namespace ats::fit::scipy_reference_test {

// Both minimise the same sum of squares; scipy stops at xtol/ftol/gtol = 1e-15 with a
// finite-difference Jacobian (≈ 1e-9 relative): agreement to 1e-6 σ (issue #20's bar).
constexpr double kSameSigmas = 1e-6;
// σ from analytic (ATS) and central-difference (reference, step 1e-6) Jacobians, and the
// temperature-noise term from an adjoint recursion (ATS) and dense matrices: 1e-5 relative.
constexpr double kSigmaRelative = 1e-5;

struct Reference {
  std::map<std::string, double> value, sigma, sigma_eiv;
};

Reference run_reference(const FitDataset& d, const std::vector<std::string>& args) {
  ::ats::test::TempDir dir("ats-scipy-ref");
  std::string bytes;
  for (const auto& s : d.samples) {
    const double rec[5] = {s.time_s, s.output, s.input_g, s.case_temp_c, s.device_temp_c.value_or(NAN)};
    bytes.append(reinterpret_cast<const char*>(rec), sizeof rec);
  }
  ::ats::test::write_file(dir / "in.f64", bytes);
  std::vector<std::string> argv = {::ats::test::fixture("fit/tests/scipy_reference_fit.py").string(), (dir / "in.f64").string(),
                                   (dir / "out.json").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  auto child = ::ats::test::Child::spawn("/usr/bin/python3", argv);
  const int code = child.wait(std::chrono::seconds(120));
  EXPECT_EQ(code, 0) << child.stderr_text();
  Reference ref;
  if (code != 0) return ref;
  const auto j = nlohmann::json::parse(::ats::test::read_file(dir / "out.json"));
  for (std::size_t k = 0; k < j["names"].size(); ++k) {
    const std::string name = j["names"][k];
    ref.value[name] = j["value"][k];
    ref.sigma[name] = j["sigma"][k];
    ref.sigma_eiv[name] = j["sigma_eiv"][k];
  }
  std::printf("reference: %s\n", j.dump().substr(0, 400).c_str());
  return ref;
}

std::vector<const Coefficient*> estimated(const FitResult& f) {
  std::vector<const Coefficient*> out;
  for (const auto& c : f.bias) out.push_back(&c);
  out.push_back(&f.k1_ref);
  for (const auto& c : f.sf) out.push_back(&c);
  for (const Coefficient* c : {&f.tau_s, &f.hysteresis_g})
    if (c->status == TermStatus::estimated) out.push_back(c);
  return out;
}

void expect_matches(const FitResult& f, const Reference& ref, const std::map<std::string, double>& ref_sigma) {
  for (const Coefficient* c : estimated(f)) {
    ASSERT_TRUE(ref.value.count(c->name)) << c->name;
    ASSERT_TRUE(c->value && c->sigma) << c->name << ": " << c->reason;
    EXPECT_LE(std::abs(*c->value - ref.value.at(c->name)), kSameSigmas * *c->sigma)
        << c->name << ": ATS " << *c->value << ", scipy " << ref.value.at(c->name) << " ± " << *c->sigma;
    EXPECT_NEAR(*c->sigma / ref_sigma.at(c->name), 1.0, kSigmaRelative) << c->name;
  }
}

TEST(ThermalFitAgainstScipy, LagFittedFromNoisyCaseTemperatureGivesScipysMinimiserAndSigmas) {
  // GIVEN a device without its own sensor, τ = 600 s, 0.01 °C case-reading noise
  test::Truth tr;
  tr.b = {1.0e-3, 20e-6, 0.08e-6};
  tr.s = {150e-6, 0.4e-6};
  tr.tau_s = 600.0;
  test::Profile p;
  p.device_sensor = false;
  p.case_noise_c = 0.01;
  p.interval_s = 60.0;  // 311 samples: scipy.signal.lsim is a Python loop
  const FitDataset d = test::simulate(tr, p, 81);
  FitOptions o = with_fixed_orders({}, 2, 2);
  o.hysteresis = false;
  o.temp_noise_c = 0.01;
  // WHEN ATS fits it (σ with the temperature noise, and without) and scipy fits it
  const auto eiv = fit_thermal_model(d, o);
  ASSERT_TRUE(eiv) << eiv.error().message;
  FitOptions plain = o;
  plain.temp_noise_c = 0.0;
  const auto res = fit_thermal_model(d, plain);
  ASSERT_TRUE(res) << res.error().message;
  const Reference ref = run_reference(d, {"--bias-order", "2", "--sf-order", "2", "--t-ref", "25", "--temp-noise-c", "0.01"});
  ASSERT_FALSE(ref.value.empty());
  // THEN the same minimiser to 1e-6 σ, and both kinds of σ
  expect_matches(eiv.value(), ref, ref.sigma_eiv);
  expect_matches(res.value(), ref, ref.sigma);
  EXPECT_EQ(eiv.value().uncertainty_method, "errors_in_variables");
  EXPECT_GT(*eiv.value().k1_ref.sigma, *res.value().k1_ref.sigma);  // the lag smooths the noise into K1
}

TEST(ThermalFitAgainstScipy, DeviceSensorWithHysteresisGivesScipysMinimiserAndSigmas) {
  // GIVEN a device sensor read with 0.02 °C noise, hysteresis 10 µg
  test::Truth tr;
  tr.h_g = 10e-6;
  test::Profile p;
  p.device_noise_c = 0.02;
  p.interval_s = 60.0;
  const FitDataset d = test::simulate(tr, p, 82);
  FitOptions o = with_fixed_orders({}, 1, 1);
  o.temp_noise_c = 0.02;
  const auto f = fit_thermal_model(d, o);
  ASSERT_TRUE(f) << f.error().message;
  const Reference ref =
      run_reference(d, {"--bias-order", "1", "--sf-order", "1", "--t-ref", "25", "--hysteresis", "--temp-noise-c", "0.02"});
  ASSERT_FALSE(ref.value.empty());
  expect_matches(f.value(), ref, ref.sigma_eiv);
}

}  // namespace ats::fit::scipy_reference_test

// coverage_bench — issue #15's Monte-Carlo: 200 seeds of the lag + temperature-noise scenario
// (fit/tests/fit_coverage.hpp), coverage of the 95 % intervals per coefficient, with the σ the fit
// reports (temperature noise propagated, docs/fit-json.md "Uncertainties") and, as the baseline in
// the same run, the residual-variance σ that ignores the temperature noise. Target: 93–97 % each.
// Usage: coverage_bench [SEEDS [INTERVAL_S [CASE_NOISE_C]]] (flags starting with '-' are ignored)   (default 200 seeds, 60 s, 0.01 °C;
// the fit is told the same noise)
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "../tests/fit_coverage.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && argv[1][0] == '-') argc = 1;  // scripts/bench passes Google Benchmark flags to every bench
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 200;
  if (seeds < 1) {
    std::fprintf(stderr, "coverage_bench: SEEDS must be a positive integer, got '%s'\n", argv[1]);
    return 2;
  }
  constexpr unsigned kFirstSeed = 5000;  // disjoint from the test's seeds
  try {
    ats::fit::test::CoverageScenario with_noise;
    if (argc > 2) with_noise.interval_s = std::atof(argv[2]);
    if (!(with_noise.interval_s > 0.0)) {
      std::fprintf(stderr, "coverage_bench: INTERVAL_S must be a number > 0, got '%s'\n", argv[2]);
      return 2;
    }
    if (argc > 3) with_noise.case_noise_c = with_noise.temp_noise_c = std::atof(argv[3]);
    ats::fit::test::CoverageScenario baseline = with_noise;
    baseline.temp_noise_c = 0.0;
    const auto eiv = ats::fit::test::lag_noise_coverage(seeds, kFirstSeed, with_noise);
    const auto plain = ats::fit::test::lag_noise_coverage(seeds, kFirstSeed, baseline);
    std::printf("coverage_bench: %d seeds, tau = 600 s, case-reading noise %g degC, 5 ug output noise, "
                "a sample every %g s, 95 %% intervals (binomial sd %.1f %%)\n",
                seeds, with_noise.case_noise_c, with_noise.interval_s, 100.0 * std::sqrt(0.95 * 0.05 / seeds));
    std::printf("  %-8s %22s %8s %24s %8s  %s\n", "coeff", "errors_in_variables", "std(z)", "baseline residual_var",
                "std(z)", "target 93-97 %");
    int met = 0;
    for (std::size_t j = 0; j < eiv.size(); ++j) {
      const double c = eiv[j].coverage();
      const bool ok = c >= 0.93 && c <= 0.97;
      met += ok;
      std::printf("  %-8s %21.1f%% %8.3f %23.1f%% %8.3f  %s\n", eiv[j].name.c_str(), 100.0 * c, eiv[j].z_std(),
                  100.0 * plain[j].coverage(), plain[j].z_std(), ok ? "met" : "NOT MET");
    }
    std::printf("  %d of %zu coefficients within 93-97 %%\n", met, eiv.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverage_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

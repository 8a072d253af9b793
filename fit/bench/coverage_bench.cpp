// coverage_bench — issue #15's Monte-Carlo: the lag + temperature-noise scenario
// (fit/tests/fit_coverage.hpp), coverage of the 95 % intervals per coefficient, with the σ the fit
// reports (temperature noise propagated, docs/fit-json.md "Uncertainties") and, as the baseline in
// the same run on the same datasets, the residual-variance σ that ignore the temperature noise.
// Target: 93–97 % each.
//
// Default 5000 seeds (≈ 35 s of one core for both σ): the binomial 95 % interval of a coverage
// is then ±0.6 % and the sampling sd of std(z) is 1/√(2·5000) = 1 %, so a σ 5 % too small shows
// as 5 sd. 200 seeds (±3 %, 7 %) cannot tell a 5 % error from chance: the bench also prints how
// the coverage scatters over blocks of 200 consecutive seeds, against what a true 95 % gives.
//
// Usage: coverage_bench [SEEDS [INTERVAL_S [CASE_NOISE_C [FIRST_SEED]]]] (default 5000 seeds, 60 s,
// 0.01 °C, 5000; the fit is told the same noise; arguments starting with '-' are ignored:
// scripts/bench passes Google Benchmark flags to every bench)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "../tests/fit_coverage.hpp"

namespace {

constexpr double kTargetLow = 0.93, kTargetHigh = 0.97, kNominal = 0.95;
constexpr int kBlockSeeds = 200;  // the seed count of the figure

struct Interval {
  double lo = 0.0, hi = 0.0;
};

// Wilson score interval of a binomial proportion, 95 %.
Interval wilson95(int hits, int n) {
  const double z = ats::fit::test::kZ95, p = static_cast<double>(hits) / n, z2n = z * z / n;
  const double centre = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z / (1.0 + z2n) * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n));
  return {centre - half, centre + half};
}

// P(lo ≤ X/n ≤ hi) for X ~ Binomial(n, p): how often a block of n intervals with true coverage p
// lands in the target.
double binomial_in_range(int n, double p, double lo, double hi) {
  double sum = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double c = static_cast<double>(k) / n;
    if (c < lo - 1e-12 || c > hi + 1e-12) continue;
    sum += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) - std::lgamma(n - k + 1.0) + k * std::log(p) +
                    (n - k) * std::log1p(-p));
  }
  return sum;
}

struct Blocks {
  std::vector<int> in_block;  ///< per block: 1 when its coverage is in target
  int in_target = 0;
  double min = 1.0, max = 0.0;
};

Blocks block_coverage(const std::vector<double>& z) {
  Blocks b;
  for (std::size_t s = 0; s + kBlockSeeds <= z.size(); s += kBlockSeeds) {
    const auto hits = std::count_if(z.begin() + static_cast<std::ptrdiff_t>(s),
                                    z.begin() + static_cast<std::ptrdiff_t>(s + kBlockSeeds),
                                    [](double v) { return std::abs(v) <= ats::fit::test::kZ95; });
    const double c = static_cast<double>(hits) / kBlockSeeds;
    const bool in = c >= kTargetLow - 1e-12 && c <= kTargetHigh + 1e-12;
    b.in_block.push_back(in);
    b.in_target += in;
    b.min = std::min(b.min, c);
    b.max = std::max(b.max, c);
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  int args = argc;
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] == '-') args = std::min(args, i);
  // Argument k as a number within [lo, hi] (default when absent); false after saying why.
  const auto arg = [&](int k, const char* name, double lo, double hi, double& out) {
    if (args <= k) return true;
    char* end = nullptr;
    const double v = std::strtod(argv[k], &end);
    if (end != argv[k] && *end == '\0' && v >= lo && v <= hi) {
      out = v;
      return true;
    }
    std::fprintf(stderr, "coverage_bench: %s must be a number in [%g, %g], got '%s'\n", name, lo, hi, argv[k]);
    return false;
  };
  double seeds_d = 5000, first_d = 5000;  // the default first seed is disjoint from the tests' 3000…3099
  ats::fit::test::CoverageScenario with_noise;
  if (!arg(1, "SEEDS", 1, 1e7, seeds_d) || !arg(2, "INTERVAL_S", 1e-3, 1e5, with_noise.interval_s) ||
      !arg(3, "CASE_NOISE_C", 0, 10, with_noise.case_noise_c) || !arg(4, "FIRST_SEED", 0, 4e9, first_d))
    return 2;
  with_noise.temp_noise_c = with_noise.case_noise_c;
  const int seeds = static_cast<int>(seeds_d);
  const auto first_seed = static_cast<unsigned>(first_d);
  try {
    ats::fit::test::CoverageScenario baseline = with_noise;
    baseline.temp_noise_c = 0.0;
    const auto eiv = ats::fit::test::lag_noise_coverage(seeds, first_seed, with_noise);
    const auto plain = ats::fit::test::lag_noise_coverage(seeds, first_seed, baseline);
    std::printf("coverage_bench: %d seeds (%u...%u), tau = 600 s, case-reading noise %g degC, 5 ug output noise, "
                "a sample every %g s; 95 %% intervals, target %.0f-%.0f %% per coefficient\n",
                seeds, first_seed, first_seed + static_cast<unsigned>(seeds) - 1, with_noise.case_noise_c,
                with_noise.interval_s, 100 * kTargetLow, 100 * kTargetHigh);
    std::printf("  std(z) should be 1; its sampling sd here is %.3f\n", 1.0 / std::sqrt(2.0 * seeds));
    std::printf("  %-7s %-31s %7s  %-8s %-22s %7s\n", "coeff", "errors_in_variables (binom 95%)", "std(z)", "target",
                "baseline residual_var", "std(z)");
    int met = 0;
    for (std::size_t j = 0; j < eiv.size(); ++j) {
      const double c = eiv[j].coverage();
      const Interval ci = wilson95(eiv[j].covered, eiv[j].total);
      const bool ok = c >= kTargetLow && c <= kTargetHigh;
      met += ok;
      std::printf("  %-7s %7.2f %% [%6.2f, %6.2f] %%     %7.3f  %-8s %13.2f %%      %7.3f\n", eiv[j].name.c_str(),
                  100 * c, 100 * ci.lo, 100 * ci.hi, eiv[j].z_std(), ok ? "met" : "NOT MET", 100 * plain[j].coverage(),
                  plain[j].z_std());
    }
    std::printf("  %d of %zu coefficients within %.0f-%.0f %%\n", met, eiv.size(), 100 * kTargetLow, 100 * kTargetHigh);
    if (seeds >= 2 * kBlockSeeds) {
      const double p_in = binomial_in_range(kBlockSeeds, kNominal, kTargetLow, kTargetHigh);
      std::printf("  blocks of %d seeds (errors_in_variables): a true 95 %% lands in %.0f-%.0f %% in %.0f %% of "
                  "blocks (binomial)\n",
                  kBlockSeeds, 100 * kTargetLow, 100 * kTargetHigh, 100 * p_in);
      std::vector<int> all_in;  // per block: every coefficient in target
      for (const auto& c : eiv) {
        const Blocks b = block_coverage(c.z);
        all_in.resize(b.in_block.size(), 1);
        for (std::size_t k = 0; k < b.in_block.size(); ++k) all_in[k] &= b.in_block[k];
        std::printf("  %-7s %2zu blocks, %5.1f-%5.1f %%, %2d in target (%.0f %%)\n", c.name.c_str(), b.in_block.size(),
                    100 * b.min, 100 * b.max, b.in_target, 100.0 * b.in_target / b.in_block.size());
      }
      std::printf("  all %zu coefficients in target in %d of %zu blocks\n", eiv.size(),
                  static_cast<int>(std::count(all_in.begin(), all_in.end(), 1)), all_in.size());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverage_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

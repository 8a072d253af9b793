// spc_detection_test.cpp — does the I-MR chart with Nelson rules catch a bias step
// where it happened, and how often does it flag a stable unit? Simulated units
// with fixed seeds (std::mt19937_64), 50 runs each, baseline = first 20 runs.
#include "ats/fit/spc.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace spc = ats::fit::spc;

namespace {

constexpr int kRuns = 50;            // runs per simulated unit (as the generator)
constexpr std::size_t kBaseline = 20;  // baseline runs for the limits
constexpr double kR2rSigmaG = 15e-6;   // run-to-run bias σ of a stable unit (DOMAIN: 10–30 µg)
constexpr int kStepRun = 30;           // 0-based run index of the injected step
constexpr double kStepSigmas = 6.0;    // step size in run-to-run σ (as ats trend-gen)
// Documented detection delay (docs/spc.md): rule 1 at the step, else rule 2 (run
// of 9 on one side) completes at most 8 runs after it.
constexpr int kMaxDelayRuns = 8;

std::vector<double> simulate_unit(std::uint64_t seed, double step_g, int step_run) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, kR2rSigmaG);
  const double b0_g = std::normal_distribution<double>(0.0, 2e-3)(rng);
  std::vector<double> x(kRuns);
  for (int j = 0; j < kRuns; ++j) x[j] = b0_g + noise(rng) + (j >= step_run ? step_g : 0.0);
  return x;
}

std::vector<spc::NelsonFlag> chart_flags(const std::vector<double>& x) {
  const auto l = spc::imr_limits(x, 0, kBaseline).value();
  return spc::nelson_rules(x, l.centre, l.sigma_within);
}

double phi_upper(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

// Per-point probability that rule r completes at a point, known centre and σ,
// independent normal points (Nelson rule windows; docs/spc.md).
std::array<double, 9> theoretical_rate() {
  const double p1 = phi_upper(1.0), p2 = phi_upper(2.0), p3 = phi_upper(3.0);
  std::array<double, 9> r{};
  r[1] = 2.0 * p3;
  r[2] = 2.0 * std::pow(0.5, 9);
  r[3] = 2.0 / 720.0;                            // 2 monotone orders of 6 out of 6!
  r[4] = 2.0 * 199360981.0 / 87178291200.0;      // 2·E14/14! (Euler zigzag number)
  r[5] = 2.0 * (3.0 * p2 * p2 * (1.0 - p2) + p2 * p2 * p2);
  r[6] = 2.0 * (5.0 * std::pow(p1, 4) * (1.0 - p1) + std::pow(p1, 5));
  r[7] = std::pow(1.0 - 2.0 * p1, 15);
  r[8] = std::pow(2.0 * p1, 8);
  return r;
}

}  // namespace

TEST(SpcDetection, AStepInBiasIsFlaggedByRuleOneAtTheRunWhereItHappened) {
  // GIVEN one unit (seed 7) with a +6σ bias step at run 30
  const auto x = simulate_unit(7, kStepSigmas * kR2rSigmaG, kStepRun);
  // WHEN charted with the first 20 runs as baseline
  const auto flags = chart_flags(x);
  // THEN rule 1 flags run 30 and no run before it
  bool at_step = false;
  for (const auto& f : flags) {
    if (f.rule == 1 && f.index == static_cast<std::size_t>(kStepRun)) at_step = true;
    if (f.rule == 1) {
      EXPECT_GE(f.index, static_cast<std::size_t>(kStepRun));
    }
  }
  EXPECT_TRUE(at_step);
}

TEST(SpcDetection, EverySimulatedStepIsFlaggedWithinTheDocumentedDelay) {
  constexpr int kUnits = 500;
  // Theory with known limits: P(rule 1 at the step) = Φ(6 − 3) = 0.9987; limits
  // estimated from 20 runs lower it a little. Require 97 % at the step itself.
  constexpr double kMinAtStepShare = 0.97;
  int at_step = 0, within_delay = 0;
  for (int u = 0; u < kUnits; ++u) {
    const double step = (u % 2 == 0 ? 1.0 : -1.0) * kStepSigmas * kR2rSigmaG;
    const auto flags = chart_flags(simulate_unit(1000 + u, step, kStepRun));
    int first = -1;
    for (const auto& f : flags) {
      const int i = static_cast<int>(f.index);
      if ((f.rule == 1 || f.rule == 2) && i >= kStepRun && (first < 0 || i < first)) first = i;
    }
    at_step += first == kStepRun ? 1 : 0;
    within_delay += (first >= kStepRun && first <= kStepRun + kMaxDelayRuns) ? 1 : 0;
  }
  std::printf("[ detection ] %d units, 6 sigma step at run %d: flagged at the step %d (%.1f %%), "
              "within %d runs %d\n",
              kUnits, kStepRun, at_step, 100.0 * at_step / kUnits, kMaxDelayRuns, within_delay);
  EXPECT_EQ(within_delay, kUnits);
  EXPECT_GE(static_cast<double>(at_step) / kUnits, kMinAtStepShare);
}

TEST(SpcDetection, FalseAlarmRateOfStableUnitsWithKnownLimitsIsWithinTheTheoreticalBound) {
  constexpr int kUnits = 1000;
  const auto theory = theoretical_rate();
  std::array<long, 9> flagged{};
  std::array<long, 9> eligible{};
  long any = 0, points = 0;
  int units_flagged = 0;
  for (int u = 0; u < kUnits; ++u) {
    // standard normal points: centre 0 and σ 1 known exactly
    std::mt19937_64 rng(90000 + u);
    std::normal_distribution<double> noise(0.0, 1.0);
    std::vector<double> x(kRuns);
    for (double& v : x) v = noise(rng);
    const auto flags = spc::nelson_rules(x, 0.0, 1.0);
    const auto per = spc::flags_per_point(x.size(), flags);
    for (int r = 1; r <= 8; ++r) eligible[r] += kRuns - spc::kNelsonWindow[r] + 1;
    for (const auto& f : flags) ++flagged[f.rule];
    for (const auto& p : per) any += p.empty() ? 0 : 1;
    points += kRuns;
    units_flagged += flags.empty() ? 0 : 1;
  }
  double bound = 0.0;
  for (int r = 1; r <= 8; ++r) {
    const double rate = static_cast<double>(flagged[r]) / static_cast<double>(eligible[r]);
    bound += theory[r];
    std::printf("[ false alarm, known limits ] rule %d: %.5f per point (theory %.5f)\n", r, rate,
                theory[r]);
    // Binomial standard error of the rate; windows overlap, so flags cluster
    // (a run of 10 gives two rule-2 flags): allow 5 standard errors, doubled.
    const double se = std::sqrt(theory[r] * (1.0 - theory[r]) / static_cast<double>(eligible[r]));
    EXPECT_NEAR(rate, theory[r], 10.0 * se + 1e-5) << "rule " << r;
  }
  const double any_rate = static_cast<double>(any) / static_cast<double>(points);
  std::printf("[ false alarm, known limits ] any rule: %.4f per point, union bound %.4f; "
              "%.1f %% of %d stable units flagged at least once in %d runs\n",
              any_rate, bound, 100.0 * units_flagged / kUnits, kUnits, kRuns);
  EXPECT_LE(any_rate, bound);
}

TEST(SpcDetection, FalseAlarmRateOfStableUnitsWithBaselineLimitsIsWithinItsBound) {
  constexpr int kUnits = 500;
  const auto theory = theoretical_rate();
  double bound = 0.0;
  for (int r = 1; r <= 8; ++r) bound += theory[r];
  // Rule 1 with limits estimated from m baseline runs (phase II points): σ̂ = MR̄/d2
  // behaves like σ·√(χ²_ν/ν) with ν ≈ 0.62·(m − 1) (MR̄ of m individuals), and
  // x − x̄ has variance σ²(1 + 1/m), so (x − x̄)/σ̂ ≈ t_ν·√(1 + 1/m):
  //   P(rule 1) ≈ 2·(1 − T_ν(3/√(1 + 1/m)))    (0.0128 for m = 20)
  const double m = static_cast<double>(kBaseline);
  const double nu = 0.62 * (m - 1.0);
  const double rule1_theory = 2.0 * (1.0 - spc::student_t_cdf(3.0 / std::sqrt(1.0 + 1.0 / m), nu));
  // The zone rules (5, 6, 8) inflate the same way; documented bound for any
  // rule (docs/spc.md): twice the known-limits union bound.
  constexpr double kEstimationFactor = 2.0;
  long any = 0, points = 0, rule1 = 0, phase2 = 0;
  int units_flagged = 0;
  for (int u = 0; u < kUnits; ++u) {
    const auto x = simulate_unit(7000 + u, 0.0, kRuns);
    const auto flags = chart_flags(x);
    for (const auto& p : spc::flags_per_point(x.size(), flags)) any += p.empty() ? 0 : 1;
    for (const auto& f : flags) rule1 += (f.rule == 1 && f.index >= kBaseline) ? 1 : 0;
    points += kRuns;
    phase2 += kRuns - static_cast<long>(kBaseline);
    units_flagged += flags.empty() ? 0 : 1;
  }
  const double any_rate = static_cast<double>(any) / static_cast<double>(points);
  const double rule1_rate = static_cast<double>(rule1) / static_cast<double>(phase2);
  std::printf("[ false alarm, 20-run baseline ] any rule: %.4f per point (bound %.4f), "
              "rule 1 after the baseline: %.4f (t approximation %.4f); %.1f %% of %d stable "
              "units flagged at least once in %d runs\n",
              any_rate, kEstimationFactor * bound, rule1_rate, rule1_theory,
              100.0 * units_flagged / kUnits, kUnits, kRuns);
  EXPECT_LE(any_rate, kEstimationFactor * bound);
  EXPECT_LE(rule1_rate, rule1_theory);
}

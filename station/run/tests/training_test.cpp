// The thermal-training rule (training.hpp) on synthetic per-cycle values built
// from known answers: the cycle at which a unit settles is a construction
// parameter of its data, the spreads are compared with a direct computation.
#include "ats/station/run/training.hpp"
#include "ats/station/run/training_session.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numeric>

namespace ats::station {
namespace training_test {

// Arithmetic on a few doubles: the spreads are exact to rounding.
constexpr double kExact = 1e-9;
constexpr double kK1_ma_per_g = 1.3;

TrainingConfig config(int max_cycles = 8, int last_n = 3) {
  TrainingConfig c;
  c.max_cycles = max_cycles;
  c.last_n = last_n;
  c.bias_spread_limit_ug = 5.0;
  c.sf_spread_limit_ppm = 8.0;
  return c;
}

CycleEstimate value(int cycle, double bias_ug, double sf_ppm) {
  CycleEstimate e;
  e.cycle = cycle;
  e.ok = true;
  e.bias_tref_g = bias_ug * 1e-6;
  e.k1_tref_ma_per_g = kK1_ma_per_g * (1.0 + sf_ppm * 1e-6);
  return e;
}

/// Untrained cycles alternate by ±amplitude; from `settle_cycle − last_n + 1`
/// on, values repeat within a fraction of the limits. The window ending at
/// settle_cycle is the first made of trained cycles only.
std::vector<CycleEstimate> settling_series(int cycles, int settle_cycle, int last_n, double amplitude_ug,
                                           double amplitude_ppm) {
  std::vector<CycleEstimate> v;
  for (int k = 1; k <= cycles; ++k) {
    const bool trained = k > settle_cycle - last_n;
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    v.push_back(trained ? value(k, 100.0 + 0.5 * sign, 0.7 * sign)
                        : value(k, 100.0 + amplitude_ug * sign, amplitude_ppm * sign));
  }
  return v;
}

double sample_std(const std::vector<double>& x) {
  const double m = std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(x.size() - 1));
}

TEST(TrainingRule, SpreadIsTheSampleStdDevOfTheLastNCyclesInMicrogAndPpm) {
  const TrainingConfig c = config(8, 3);
  const std::vector<CycleEstimate> h = {value(1, 50, 40), value(2, 10, 1), value(3, 12, 4), value(4, 17, -2)};
  const TrainingSpread s = training_spread(h, c);
  ASSERT_TRUE(s.evaluated);
  EXPECT_EQ(s.n_used, 3);
  EXPECT_EQ(s.first_cycle, 2);
  EXPECT_NEAR(s.bias_spread_ug, sample_std({10, 12, 17}), kExact);
  std::vector<double> k1;
  for (int i = 1; i < 4; ++i) k1.push_back(h[static_cast<std::size_t>(i)].k1_tref_ma_per_g);
  const double mean = std::accumulate(k1.begin(), k1.end(), 0.0) / 3.0;
  EXPECT_NEAR(s.sf_spread_ppm, sample_std(k1) / mean * 1e6, kExact);
}

TEST(TrainingRule, IsNotEvaluatedBeforeNCyclesOrWithACycleWithoutEstimate) {
  const TrainingConfig c = config(8, 3);
  EXPECT_FALSE(training_spread({value(1, 0, 0), value(2, 0, 0)}, c).evaluated);
  CycleEstimate failed;
  failed.cycle = 2;
  failed.error = "fit failed";
  const TrainingSpread s = training_spread({value(1, 0, 0), failed, value(3, 0, 0)}, c);
  EXPECT_FALSE(s.evaluated);
  EXPECT_FALSE(s.within_limits);
  EXPECT_NE(s.reason.find("cycle 2 has no estimate"), std::string::npos) << s.reason;
}

TEST(TrainingRule, LimitsAreInclusiveAndEachParameterCanFailAlone) {
  const TrainingConfig c = config(8, 2);
  // Two values ±d around a mean have a sample std of d·√2.
  const double d_at_limit_ug = c.bias_spread_limit_ug / std::sqrt(2.0) * (1.0 - 1e-12);
  EXPECT_TRUE(training_spread({value(1, -d_at_limit_ug, 0), value(2, d_at_limit_ug, 0)}, c).within_limits);
  const TrainingSpread sf_only = training_spread({value(1, 0, -10), value(2, 0, 10)}, c);
  EXPECT_TRUE(sf_only.evaluated);
  EXPECT_FALSE(sf_only.within_limits);
  EXPECT_LT(sf_only.bias_spread_ug, c.bias_spread_limit_ug);
  EXPECT_NE(sf_only.reason.find("SF spread"), std::string::npos) << sf_only.reason;
}

TEST(TrainingTracker, SettlesExactlyAtTheConstructedCycleAndStopsTheRunThere) {
  constexpr int kSettleCycle = 5;
  const TrainingConfig c = config(8, 3);
  const auto a = settling_series(8, kSettleCycle, c.last_n, 20.0, 30.0);
  const auto b = settling_series(8, kSettleCycle - 1, c.last_n, 25.0, 10.0);  // settles one cycle earlier
  TrainingTracker t(c, {"A", "B"}, 8);
  for (int k = 1; k <= 8; ++k) {
    const CycleOutcome o = t.end_cycle(k, {a[static_cast<std::size_t>(k - 1)], b[static_cast<std::size_t>(k - 1)]});
    ASSERT_EQ(o.devices.size(), 2u);
    EXPECT_EQ(o.devices[1].status, k >= kSettleCycle - 1 ? TrainingStatus::settled : TrainingStatus::training) << k;
    EXPECT_EQ(o.devices[0].status, k >= kSettleCycle ? TrainingStatus::settled : TrainingStatus::training) << k;
    if (k < kSettleCycle) {
      EXPECT_FALSE(o.stop) << k;
      EXPECT_FALSE(o.final_cycle) << k;
      continue;
    }
    EXPECT_TRUE(o.stop);
    EXPECT_TRUE(o.final_cycle);
    EXPECT_EQ(o.devices[0].settled_at_cycle, kSettleCycle);
    EXPECT_EQ(o.devices[1].settled_at_cycle, kSettleCycle - 1);
    break;
  }
  EXPECT_TRUE(t.finished());
}

TEST(TrainingTracker, AUnitThatNeverSettlesIsNotSettledAtMaxCycles) {
  constexpr int kMaxCycles = 6;
  const TrainingConfig c = config(kMaxCycles, 3);
  const auto good = settling_series(kMaxCycles, 3, c.last_n, 20.0, 30.0);
  TrainingTracker t(c, {"GOOD", "BAD"}, 10);
  CycleOutcome o;
  for (int k = 1; k <= kMaxCycles; ++k) {
    const double sign = (k % 2 == 0) ? 1.0 : -1.0;
    o = t.end_cycle(k, {good[static_cast<std::size_t>(k - 1)], value(k, 40.0 * sign, 0.0)});
    if (k < kMaxCycles) {
      EXPECT_FALSE(o.stop) << k;
    }
  }
  EXPECT_TRUE(o.stop);
  EXPECT_TRUE(o.final_cycle);
  EXPECT_TRUE(o.concluded);
  EXPECT_NE(o.reason.find("max_cycles"), std::string::npos) << o.reason;
  EXPECT_EQ(o.devices[0].status, TrainingStatus::settled);
  EXPECT_EQ(o.devices[1].status, TrainingStatus::not_settled);
  EXPECT_NE(format_training_line(o.devices[1], c).find("NOT SETTLED within 6 cycle(s)"), std::string::npos);
}

TEST(TrainingTracker, WithoutStopEarlyItCyclesOnUntilMaxCyclesOnceEveryUnitSettled) {
  TrainingConfig c = config(6, 3);
  c.stop_early = false;
  const auto a = settling_series(6, 3, c.last_n, 20.0, 30.0);
  TrainingTracker t(c, {"A"}, 10);
  for (int k = 1; k <= 6; ++k) {
    const CycleOutcome o = t.end_cycle(k, {a[static_cast<std::size_t>(k - 1)]});
    EXPECT_EQ(o.stop, k == 6) << k;
    if (k >= 3) {
      EXPECT_EQ(o.devices[0].status, TrainingStatus::settled) << k;
    }
    EXPECT_EQ(o.devices[0].settled_at_cycle, k >= 3 ? 3 : 0) << k;
  }
}

TEST(TrainingTracker, AProfileShorterThanMaxCyclesEndsTrainingAtItsLastCycle) {
  const TrainingConfig c = config(10, 3);
  TrainingTracker t(c, {"A"}, 2);
  EXPECT_FALSE(t.end_cycle(1, {value(1, 0, 0)}).final_cycle);
  const CycleOutcome o = t.end_cycle(2, {value(2, 30, 0)});
  EXPECT_TRUE(o.final_cycle);
  EXPECT_FALSE(o.stop);  // the profile ends by itself
  EXPECT_FALSE(o.concluded);
  EXPECT_FALSE(t.concluded());
  EXPECT_EQ(o.devices[0].status, TrainingStatus::not_settled);
}

TEST(TrainingTracker, RefusesACycleThatIsNotAfterTheLastOne) {
  TrainingTracker t(config(), {"A"}, 8);
  (void)t.end_cycle(2, {value(2, 0, 0)});
  EXPECT_THROW((void)t.end_cycle(2, {value(2, 0, 0)}), std::invalid_argument);
}

TEST(TrainingEvents, DetailJsonHoldsTheCycleSpreadsLimitsAndDecision) {
  const TrainingConfig c = config(8, 2);
  TrainingTracker t(c, {"A"}, 8);
  (void)t.end_cycle(1, {value(1, 10, 1)});
  const CycleOutcome o = t.end_cycle(2, {value(2, 12, 2)});
  const auto j = nlohmann::json::parse(training_decision_json(o.devices[0], c));
  EXPECT_EQ(j["serial"], "A");
  EXPECT_EQ(j["cycle"], 2);
  EXPECT_EQ(j["status"], "settled");
  EXPECT_TRUE(j["settled"].get<bool>());
  EXPECT_EQ(j["settled_at_cycle"], 2);
  EXPECT_NEAR(j["bias_tref_ug"].get<double>(), 12.0, kExact);
  EXPECT_NEAR(j["bias_spread_ug"].get<double>(), sample_std({10, 12}), kExact);
  EXPECT_DOUBLE_EQ(j["bias_limit_ug"].get<double>(), c.bias_spread_limit_ug);
  EXPECT_DOUBLE_EQ(j["sf_limit_ppm"].get<double>(), c.sf_spread_limit_ppm);
  const auto s = nlohmann::json::parse(cycle_outcome_json(o, c));
  EXPECT_EQ(s["cycle"], 2);
  EXPECT_TRUE(s["stop"].get<bool>());
  EXPECT_EQ(s["settled"], nlohmann::json::array({"A"}));
}

}  // namespace training_test
}  // namespace ats::station

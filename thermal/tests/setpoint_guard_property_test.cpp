// Property: whatever the profile and whatever the chamber and scanner report
// (random values, NaN, ±inf, dropped replies, outages), no setpoint the
// ProfileRunner writes is outside the plan's limits, none is NaN, no two
// setpoints the controller holds one after the other differ by more than
// max_rate_c_per_min × the time between them — the first of the run counted
// from the setpoint the controller held before — and a NaN device reading
// always leads to the safe state. (The same property over real Modbus, with
// mode changes and SIGTERM-like exits: tests/chamber_safety_rig_test.cpp.)
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace ats::thermal {
// Named, not anonymous: setpoint_guard_test.cpp has its own kInf / kEpsC and may share a unity batch.
namespace setpoint_guard_property_test {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEpsC = 1e-9;  // rounding slack

struct Write {
  double t_s;
  double setpoint_c;
  double device_c;  ///< the device reading of that control period (may be NaN)
  long failures_before = 0;  ///< failed chamber calls up to this write (any kind)
};

/// A chamber whose readings are random walks with random garbage mixed in.
class RandomChamber final : public Chamber {
 public:
  RandomChamber(std::mt19937_64& rng, const Clock& clock, const ThermalLimits& l) : rng_(rng), clock_(clock), l_(l) {
    air_c_ = l.min_dut_temp_c + (l.max_dut_temp_c - l.min_dut_temp_c) * u();
    held_c_ = l.min_air_temp_c + (l.max_air_temp_c - l.min_air_temp_c) * u();  // left by a previous test
    initial_held_c = held_c_;
  }
  Result<ChamberReading> read() override {
    if (auto e = fail()) return std::unexpected(*e);
    air_c_ += (u() - 0.5) * 4.0;
    air_c_ = std::clamp(air_c_, l_.min_air_temp_c - 5.0, l_.max_air_temp_c + 5.0);
    ChamberReading r;
    r.air_temp_c = garbage(air_c_);
    r.setpoint_c = held_c_;
    r.running = true;
    if (first_read_s < 0.0) first_read_s = clock_.now_s();
    return r;
  }
  Result<double> read_setpoint_c() override {
    if (auto e = fail()) return std::unexpected(*e);
    return held_c_;
  }
  Status write_setpoint_c(double sp) override {
    if (auto e = fail()) return std::unexpected(*e);
    held_c_ = sp;
    writes.push_back({clock_.now_s(), sp, current_device_c, failures_});
    return {};
  }
  bool has_ramp_rate() const override { return true; }
  Status write_ramp_rate_c_per_min(double) override { return status(); }
  Status start() override { return status(); }
  Status stop() override { return status(); }
  std::string endpoint() const override { return "random://"; }

  double garbage(double v) {
    const double p = u();
    if (p < 0.02) return std::nan("");
    if (p < 0.03) return kInf;
    if (p < 0.04) return -kInf;
    if (p < 0.05) return v + 500.0;
    return v;
  }
  double u() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  std::vector<Write> writes;
  double current_device_c = 0.0;
  double drop_probability = 0.05;
  double initial_held_c = 0.0;
  double first_read_s = -1.0;
  long failures_ = 0;

 private:
  /// Mostly retryable failures, a few fatal ones.
  std::optional<Error> fail() {
    if (u() < drop_probability) {
      ++failures_;
      return Error{u() < 0.02 ? OutcomeKind::fatal : OutcomeKind::retryable, "random failure"};
    }
    return std::nullopt;
  }
  Status status() {
    if (auto e = fail()) return std::unexpected(*e);
    return {};
  }
  std::mt19937_64& rng_;
  const Clock& clock_;
  ThermalLimits l_;
  double air_c_;
  double held_c_;
};

ProfileSpec random_profile(std::mt19937_64& rng, const ThermalLimits& l) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto temp = [&] { return l.min_dut_temp_c + (l.max_dut_temp_c - l.min_dut_temp_c) * u(rng); };
  ProfileSpec p;
  p.start_temp_c = temp();
  p.repeat_count = 1 + static_cast<int>(3 * u(rng));
  const int n = 1 + static_cast<int>(5 * u(rng));
  for (int i = 0; i < n; ++i) {
    SegmentSpec s;
    const double k = u(rng);
    if (k < 0.3) {
      s.kind = SegmentKind::hold;
      s.duration_s = 600.0 * u(rng);
    } else if (k < 0.7) {
      s.kind = SegmentKind::ramp;
      s.target_c = temp();
      s.rate_c_per_min = l.max_rate_c_per_min * (0.05 + 0.95 * u(rng));
    } else {
      s.kind = SegmentKind::soak;
      s.target_c = temp();
      s.stable_rate_c_per_min = 0.01 + 0.5 * u(rng);
      s.stable_for_s = 300.0 * u(rng);
      s.max_duration_s = s.stable_for_s + 1200.0 * u(rng) + 1.0;
    }
    p.segments.push_back(s);
  }
  return p;
}

TEST(SetpointGuardProperty, TheRunnerNeverWritesASetpointOutsideThePlanLimits) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr int kCases = 1500;
  constexpr int kPeriodsPerCase = 200;
  std::size_t total_writes = 0, nan_periods_while_active = 0, safe_after_nan = 0;
  for (int c = 0; c < kCases; ++c) {
    ThermalLimits l;
    l.min_air_temp_c = -70.0 + 30.0 * u(rng);
    l.max_air_temp_c = 60.0 + 90.0 * u(rng);
    l.min_dut_temp_c = l.min_air_temp_c + 5.0 * u(rng);
    l.max_dut_temp_c = l.max_air_temp_c - 5.0 * u(rng);
    l.max_rate_c_per_min = 0.2 + 5.0 * u(rng);
    l.max_air_dut_diff_c = 2.0 + 25.0 * u(rng);
    const ProfileSpec spec = random_profile(rng, l);
    auto tl = build_timeline(spec, l);
    ASSERT_TRUE(tl) << tl.error().message;

    RunnerConfig cfg;
    cfg.control.mode = u(rng) < 0.5 ? ControlMode::cascade : ControlMode::air_following;
    cfg.control_period_s = 1.0 + 9.0 * u(rng);
    cfg.retries_per_call = static_cast<int>(3 * u(rng));
    cfg.max_outage_s = 60.0 * u(rng);
    cfg.safe.action = u(rng) < 0.5 ? SafeAction::hold : SafeAction::go_to_safe_temp;
    cfg.safe.safe_temp_c = l.min_dut_temp_c + (l.max_dut_temp_c - l.min_dut_temp_c) * u(rng);
    cfg.safe.safe_hold_s = 1000.0 * u(rng);
    cfg.safe.resume_when_clear = u(rng) < 0.7;

    SteppedClock clock;
    RandomChamber chamber(rng, clock, l);
    chamber.drop_probability = 0.1 * u(rng);
    double device_c = spec.start_temp_c;
    const auto device = [&]() -> std::optional<double> {
      device_c += (u(rng) - 0.5) * 3.0;
      const double p = u(rng);
      double v = device_c;
      if (p < 0.03) v = std::nan("");
      else if (p < 0.04) v = kInf;
      else if (p < 0.05) v = -kInf;
      else if (p < 0.06) v = device_c + 300.0;
      if (p > 0.995) {  // scanner returned nothing
        chamber.current_device_c = NAN;
        return std::nullopt;
      }
      chamber.current_device_c = v;
      return v;
    };
    ProfileRunner runner(chamber, clock, tl.value(), l, cfg, device);
    for (int k = 0; k < kPeriodsPerCase && !runner.done(); ++k) {
      const RunPhase before = runner.state().phase;
      chamber.current_device_c = NAN;
      runner.step();
      const bool active = before == RunPhase::running || before == RunPhase::preconditioning;
      if (active && std::isnan(chamber.current_device_c)) {
        ++nan_periods_while_active;
        const RunPhase after = runner.state().phase;
        if (after == RunPhase::safe_state || after == RunPhase::stopped) ++safe_after_nan;
      }
    }
    const auto& w = chamber.writes;
    if (!w.empty()) {  // the first write: from what the controller held when the run first read it
      const double step = l.max_rate_c_per_min * (w[0].t_s - chamber.first_read_s) / 60.0;
      ASSERT_LE(std::abs(w[0].setpoint_c - chamber.initial_held_c), step + kEpsC) << "case " << c;
    }
    for (std::size_t i = 0; i < w.size(); ++i) {
      ASSERT_TRUE(std::isfinite(w[i].setpoint_c)) << "case " << c;
      ASSERT_GE(w[i].setpoint_c, l.min_air_temp_c) << "case " << c;
      ASSERT_LE(w[i].setpoint_c, l.max_air_temp_c) << "case " << c;
      if (i > 0) {
        const double step = l.max_rate_c_per_min * (w[i].t_s - w[i - 1].t_s) / 60.0;
        ASSERT_LE(std::abs(w[i].setpoint_c - w[i - 1].setpoint_c), step + kEpsC) << "case " << c;
        const double d = w[i].device_c;
        // (After a failed call the runner cannot tell which of two setpoints the
        // controller holds: the rate band around both has priority over the difference band.
        // After periods without a write (bad readings) the band grows by at most two control periods.)
        const double reach = l.max_rate_c_per_min * std::min(w[i].t_s - w[i - 1].t_s, 2.0 * cfg.control_period_s) / 60.0;
        const bool diff_reachable = std::isfinite(d) && w[i].failures_before == w[i - 1].failures_before &&
                                    !(w[i - 1].t_s == w[i].t_s) &&
                                    std::abs(w[i - 1].setpoint_c - d) <= l.max_air_dut_diff_c + reach &&
                                    d >= l.min_dut_temp_c && d <= l.max_dut_temp_c;
        if (diff_reachable) {
          ASSERT_LE(std::abs(w[i].setpoint_c - d), l.max_air_dut_diff_c + kEpsC)
              << "case " << c << " i " << i << " t " << w[i].t_s << " prev " << w[i - 1].setpoint_c << " at "
              << w[i - 1].t_s << " sp " << w[i].setpoint_c << " dev " << d << " step " << step;
        }
      }
    }
    total_writes += w.size();
  }
  EXPECT_GT(total_writes, static_cast<std::size_t>(kCases) * 5);  // writes really happened
  EXPECT_GT(nan_periods_while_active, 100u);                      // NaN readings really hit active runs
  EXPECT_EQ(safe_after_nan, nan_periods_while_active);            // every one led to the safe state
}

}  // namespace setpoint_guard_property_test
}  // namespace ats::thermal

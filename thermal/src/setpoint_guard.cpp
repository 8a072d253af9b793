#include "ats/thermal/setpoint_guard.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ats::thermal {

namespace {
// Named apart from timeline.cpp's bad(): both files can land in one unity batch.
std::unexpected<Error> bad_limits(const std::string& msg) { return fatal("limits: " + msg); }
}  // namespace

Status validate_limits(const ThermalLimits& l) {
  const struct {
    const char* name;
    double v;
  } fields[] = {{"min_air_temp_c", l.min_air_temp_c}, {"max_air_temp_c", l.max_air_temp_c},
                {"min_dut_temp_c", l.min_dut_temp_c}, {"max_dut_temp_c", l.max_dut_temp_c},
                {"max_rate_c_per_min", l.max_rate_c_per_min}, {"max_air_dut_diff_c", l.max_air_dut_diff_c}};
  for (const auto& f : fields)
    if (!std::isfinite(f.v)) return bad_limits(std::string(f.name) + " must be finite");
  if (!(l.min_air_temp_c < l.max_air_temp_c)) return bad_limits("min_air_temp_c must be below max_air_temp_c");
  if (!(l.min_dut_temp_c < l.max_dut_temp_c)) return bad_limits("min_dut_temp_c must be below max_dut_temp_c");
  if (l.min_dut_temp_c < l.min_air_temp_c || l.max_dut_temp_c > l.max_air_temp_c)
    return bad_limits("DUT range [min_dut_temp_c, max_dut_temp_c] must lie inside the air range");
  if (!(l.max_rate_c_per_min > 0.0)) return bad_limits("max_rate_c_per_min must be > 0");
  if (!(l.max_air_dut_diff_c > 0.0)) return bad_limits("max_air_dut_diff_c must be > 0");
  return {};
}

SetpointGuard::SetpointGuard(const ThermalLimits& limits) : limits_(limits) {
  if (auto st = validate_limits(limits); !st) throw std::invalid_argument(st.error().message);
}

GuardDecision SetpointGuard::limit(double t_s, double requested_c, std::optional<double> device_temp_c) const {
  GuardDecision d;
  d.requested_c = requested_c;
  double x = requested_c;
  if (!std::isfinite(x)) {
    d.request_invalid = true;
    x = last_c_ ? *last_c_ : 0.5 * (limits_.min_dut_temp_c + limits_.max_dut_temp_c);
  }
  // A: air limits.
  double lo = limits_.min_air_temp_c, hi = limits_.max_air_temp_c;
  // S: rate band around the last committed setpoint and every uncertain attempt since.
  if (last_c_ && last_t_s_) {
    const auto band = [&](double at_s, double value_c) {
      double dt_s = std::isfinite(t_s) ? t_s - at_s : 0.0;
      dt_s = std::clamp(dt_s, 0.0, max_interval_s_);
      const double step_c = limits_.max_rate_c_per_min * dt_s / 60.0;
      return std::pair<double, double>{value_c - step_c, value_c + step_c};
    };
    auto [slo, shi] = band(*last_t_s_, *last_c_);
    for (const auto& [at_s, value_c] : attempts_) {
      const auto [alo, ahi] = band(at_s, value_c);
      if (std::max(slo, alo) <= std::min(shi, ahi)) {  // both can hold: stay within both
        slo = std::max(slo, alo);
        shi = std::min(shi, ahi);
      }
    }
    lo = std::max(lo, slo);
    hi = std::min(hi, shi);
    if (lo > hi) lo = hi = std::clamp(*last_c_, limits_.min_air_temp_c, limits_.max_air_temp_c);
  }
  const double lo_as = lo, hi_as = hi;
  // D: air–device difference band.
  if (device_temp_c && std::isfinite(*device_temp_c)) {
    const double dlo = *device_temp_c - limits_.max_air_dut_diff_c;
    const double dhi = *device_temp_c + limits_.max_air_dut_diff_c;
    if (std::max(lo, dlo) <= std::min(hi, dhi)) {
      lo = std::max(lo, dlo);
      hi = std::min(hi, dhi);
    } else {
      d.diff_unreachable = true;
      lo = hi = (dhi < lo) ? lo : hi;  // nearest point of A ∩ S to D
    }
  }
  const double out = std::clamp(x, lo, hi);
  if (out != x) {
    // Attribute the clip: air limit, rate band, or difference band.
    if (x < limits_.min_air_temp_c || x > limits_.max_air_temp_c) d.clipped_air = true;
    const double after_as = std::clamp(x, lo_as, hi_as);
    if (after_as != std::clamp(x, limits_.min_air_temp_c, limits_.max_air_temp_c)) d.clipped_rate = true;
    if (out != after_as || d.diff_unreachable) d.clipped_diff = true;
  }
  d.setpoint_c = out;
  return d;
}

void SetpointGuard::set_max_interval_s(double max_interval_s) {
  if (!(max_interval_s > 0.0)) throw std::invalid_argument("SetpointGuard: max_interval_s must be > 0");
  max_interval_s_ = max_interval_s;
}

void SetpointGuard::commit(double t_s, double written_c) {
  if (!std::isfinite(written_c)) throw std::logic_error("SetpointGuard::commit: non-finite setpoint");
  last_c_ = written_c;
  last_t_s_ = t_s;
  attempts_.clear();
}

bool SetpointGuard::may_hold(double setpoint_c, double tolerance_c) const {
  if (!last_c_) return false;
  if (std::abs(setpoint_c - *last_c_) <= tolerance_c) return true;
  return std::any_of(attempts_.begin(), attempts_.end(),
                     [&](const auto& a) { return std::abs(setpoint_c - a.second) <= tolerance_c; });
}

void SetpointGuard::attempted(double t_s, double value_c) {
  if (!std::isfinite(value_c) || !last_c_) return;
  if (attempts_.size() >= kMaxAttempts) attempts_.erase(attempts_.begin());
  attempts_.emplace_back(t_s, value_c);
}

}  // namespace ats::thermal

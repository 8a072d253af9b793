// plan_check_trajectory.cpp — the plan's thermal history on the chamber model in
// simulated time, and the readings a device will give along it (plan_check.hpp).
#include "ats/fit/lag.hpp"
#include "ats/station/run/engine.hpp"
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/run/run_sample.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/chamber_model_adapter.hpp"
#include "ats/thermal/clocks.hpp"
#include "ats/thermal/profile_runner.hpp"
#include "ats/thermal/timeline.hpp"

#include <algorithm>
#include <cmath>

namespace ats::station {

namespace {
// Simulated-time cap of the trajectory: twice the nominal total (soaks may take longer
// than estimated) plus the longest preconditioning we accept from the chamber's start.
constexpr double kCapNominalFactor = 2.0;
constexpr double kCapExtra_s = 6 * 3600.0;

using thermal::fatal;

bool same_angle(double a, double b) { return std::abs(a - b) < 1e-9; }

// Linear interpolation of a series sampled at t_k = time[k] (clamped at the ends).
double interpolate(const std::vector<double>& time, const std::vector<double>& v, double t) {
  if (t <= time.front()) return v.front();
  if (t >= time.back()) return v.back();
  const auto it = std::upper_bound(time.begin(), time.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - time.begin());
  const double f = (t - time[k - 1]) / (time[k] - time[k - 1]);
  return v[k - 1] + f * (v[k] - v[k - 1]);
}
}  // namespace

thermal::Result<PlanTrajectory> simulate_plan_trajectory(const Plan& plan, const thermal::ChamberParams& chamber) {
  auto timeline = thermal::build_timeline(plan.profile, plan.limits);
  if (!timeline) return fatal(plan.path.string() + ": profile: " + timeline.error().message);
  const double cap_s = kCapNominalFactor * timeline.value().total_s + kCapExtra_s;
  thermal::ChamberModel model(chamber, static_cast<int>(std::max<std::size_t>(1, plan.devices.size())));
  thermal::InProcessChamber link(model);
  thermal::SteppedClock clock(0.0, [&model](double dt_s) { model.advance_s(dt_s); });
  thermal::DeviceTempFn device_temp;  // empty: the chamber's product probe (fixture channel)
  if (!plan.fixture_channel) device_temp = [&model]() -> std::optional<double> { return model.mean_device_temp_c(); };
  thermal::ProfileRunner runner(link, clock, timeline.value(), plan.limits, runner_config_for(plan), device_temp);

  PlanTrajectory out;
  out.fixture_to_case_tau_s = chamber.device_tau_s();
  for (;;) {
    const double t = clock.now_s();
    out.time_s.push_back(t);
    out.case_temp_c.push_back(model.mean_device_temp_c());
    out.fixture_temp_c.push_back(model.true_fixture_temp_c());
    if (!runner.step()) break;
    if (t > cap_s)
      return fatal(plan.path.string() + ": profile: the simulated run did not complete within " +
                   thermal::format_duration_s(cap_s) + " (phase " + thermal::run_phase_name(runner.state().phase) + ")");
  }
  out.duration_s = clock.now_s();
  out.completed = runner.state().phase == thermal::RunPhase::completed;
  if (!out.completed)
    return fatal(plan.path.string() + ": profile: the simulated run stopped in safe state: " + runner.state().safe_reason);
  return out;
}

thermal::Result<std::vector<fit::FitSample>> predicted_samples(const Plan& plan, const PlanTrajectory& tr,
                                                               std::size_t device_index,
                                                               const SimAccelerometerParams& model) {
  const DeviceSpec& d = plan.devices.at(device_index);
  const bool sensor = d.temp_channel.has_value();
  if (!sensor && !plan.fixture_channel)
    return fatal(plan.path.string() + ": devices[" + std::to_string(device_index) + "] (" + d.serial +
                 "): no temp_channel and no scanner.fixture_channel: the fit needs a temperature reading");
  if (tr.time_s.size() < 2) return fatal(plan.path.string() + ": profile: simulated run shorter than two samples");
  // Positions read in one sample, in order; each read after its share of the sample time.
  std::vector<double> angles;
  const bool fixed = !plan.positioner.has_value();
  for (double a : sample_angles_deg(plan)) {
    if (fixed) {
      angles.push_back(d.positions_deg.empty() ? 0.0 : d.positions_deg.front());
      break;
    }
    if (std::any_of(d.positions_deg.begin(), d.positions_deg.end(), [&](double p) { return same_angle(p, a); }))
      angles.push_back(a);
  }
  const std::size_t n_angles_all = fixed ? 1 : plan.positioner->positions_deg.size();
  const double per_position_s = scan_duration_s(plan) / static_cast<double>(std::max<std::size_t>(1, n_angles_all));
  std::vector<double> read_time_s, read_case_c, read_angle;
  for (double t : tr.time_s) {
    if (t > tr.duration_s) break;
    std::size_t p = 0;
    for (double a : sample_angles_deg(plan)) {
      const double at = t + static_cast<double>(p++) * per_position_s;
      if (fixed) a = angles.front();
      else if (std::none_of(angles.begin(), angles.end(), [&](double x) { return same_angle(x, a); })) continue;
      read_time_s.push_back(at);
      read_case_c.push_back(interpolate(tr.time_s, tr.case_temp_c, at));
      read_angle.push_back(a);
      if (fixed) break;
    }
  }
  const std::vector<double> element_c = fit::lag_temperature(read_time_s, read_case_c, model.tau_s).temp_c;
  std::vector<fit::FitSample> out;
  out.reserve(read_time_s.size());
  for (std::size_t i = 0; i < read_time_s.size(); ++i) {
    fit::FitSample s;
    s.time_s = read_time_s[i];
    const AxisInputs g = gravity_at_angle(read_angle[i]);
    s.input_g = g.a_i_g;
    s.pendulous_g = g.a_p_g;
    s.output_axis_g = g.a_o_g;
    if (sensor) {
      s.device_temp_c = element_c[i] + model.temp_sensor_offset_c;
      s.case_temp_c = read_case_c[i];
    } else {
      s.case_temp_c = interpolate(tr.time_s, tr.fixture_temp_c, read_time_s[i]);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace ats::station

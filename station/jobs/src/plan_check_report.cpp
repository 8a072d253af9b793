// plan_check_report.cpp — `ats plan check`: groups of devices, noise levels, the
// covariance prediction per group and the verdict against the plan's limit (plan_check.hpp).
#include "ats/station/jobs/plan_check.hpp"
#include "ats/station/run/training_session.hpp"
#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/fit/units.hpp"
#include "ats/input/number_text.hpp"

#include <algorithm>
#include <map>
#include <tuple>

namespace ats::station {

namespace {
using fit::kUgPerG;

using thermal::fatal;

std::filesystem::path or_default(const std::filesystem::path& p, const char* name) {
  return p.empty() ? std::filesystem::path(ATS_SOURCE_DIR) / "fixtures" / "rig" / name : p;
}
}  // namespace

fit::FitOptions plan_check_fit_options(const Plan& plan, const PlanCheckOptions& o) {
  fit::FitOptions f = fixed_order_fit_options(plan, o.bias_order.value_or(plan.fit.max_bias_order),
                                              o.sf_order.value_or(plan.fit.max_sf_order),
                                              /*k2_and_misalignment=*/true);
  f.max_bias_order = f.bias_order;
  f.max_sf_order = f.sf_order;
  return f;
}

fit::NominalCoefficients nominal_of(const SimAccelerometerParams& d, double extra_tau_s) {
  fit::NominalCoefficients n;
  n.t_ref_c = d.t_ref_c;
  n.bias_g = d.bias_g;
  n.k1_ref_per_g = d.k1_ref_ma_per_g;
  n.sf_per_c = d.sf_tc;
  n.k2_g_per_g2 = d.k2_g_per_g2;
  n.delta_o_rad = d.delta_o_rad;
  n.delta_p_rad = d.delta_p_rad;
  n.tau_s = d.tau_s + extra_tau_s;
  n.hysteresis_g = d.hysteresis_ug / kUgPerG;
  return n;
}

thermal::Result<PlanCheckReport> check_plan_covariance(const Plan& plan, const PlanCheckOptions& o) {
  const auto chamber_file = or_default(o.chamber_file, "chamber.toml");
  const auto model_file = or_default(o.device_model_file, "devices.toml");
  auto chamber = thermal::load_chamber_params(chamber_file.string());
  if (!chamber) return std::unexpected(chamber.error());
  auto models = load_devices_toml(model_file.string());
  if (!models) return std::unexpected(models.error());
  const auto& pool = models.value().devices;
  if (pool.empty()) return fatal(model_file.string() + ": no [[device]]: need at least one device model");
  if (plan.devices.empty()) return fatal(plan.path.string() + ": devices: the plan has no device");

  auto tr = simulate_plan_trajectory(plan, chamber.value());
  if (!tr) return std::unexpected(tr.error());

  PlanCheckReport rep;
  rep.plan_path = plan.path.string();
  rep.duration_s = tr.value().duration_s;
  rep.interval_s = plan.interval_s;
  rep.n_devices = static_cast<int>(plan.devices.size());
  rep.fit_options = plan_check_fit_options(plan, o);
  if (plan.check) rep.residual_limit_ug = plan.check->residual_limit_ug;

  // Devices sharing (model, positions, temperature source) share one prediction.
  std::map<std::tuple<std::string, std::vector<double>, bool>, std::size_t> group_of;
  std::vector<std::size_t> first_device;
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const DeviceSpec& d = plan.devices[i];
    const auto key = std::make_tuple(d.model, d.positions_deg, d.temp_channel.has_value());
    auto [it, fresh] = group_of.emplace(key, rep.groups.size());
    if (fresh) {
      DeviceGroupCheck g;
      g.model = d.model;
      g.positions_deg = d.positions_deg;
      g.device_sensor = d.temp_channel.has_value();
      rep.groups.push_back(g);
      first_device.push_back(i);
    }
    rep.groups[it->second].serials.push_back(d.serial);
  }

  for (std::size_t gi = 0; gi < rep.groups.size(); ++gi) {
    DeviceGroupCheck& g = rep.groups[gi];
    const std::size_t dev = first_device[gi];
    const SimAccelerometerParams& m = pool[dev % pool.size()];
    g.representative = m.serial;
    // Noise: command line, else plan [check], else the device model.
    if (o.noise_ug) g.noise.output_noise_ug = *o.noise_ug, g.noise_source = "command line";
    else if (plan.check) g.noise.output_noise_ug = plan.check->noise_ug, g.noise_source = "plan [check]";
    else g.noise.output_noise_ug = m.noise_ug, g.noise_source = "device model " + model_file.filename().string();
    g.noise.temp_noise_c = o.temp_noise_c ? *o.temp_noise_c
                                          : (plan.check ? plan.check->temp_noise_c : m.temp_sensor_noise_c);
    if (!(g.noise.output_noise_ug > 0.0))
      return fatal(g.noise_source + ": output noise must be > 0 µg, got " +
                   input::number_text("%.3g", g.noise.output_noise_ug) + " (give --noise-ug or plan [check] noise_ug)");
    auto samples = predicted_samples(plan, tr.value(), dev, m);
    if (!samples) return std::unexpected(samples.error());
    const double extra_tau = g.device_sensor ? 0.0 : tr.value().fixture_to_case_tau_s;
    auto cov = fit::predict_plan_covariance(samples.value(), nominal_of(m, extra_tau), g.noise, rep.fit_options);
    if (!cov)
      return fatal(plan.path.string() + ": devices[" + std::to_string(dev) + "] (" + plan.devices[dev].serial +
                   "): covariance analysis: " + cov.error().message);
    g.covariance = std::move(cov.value());
    rep.residual_max_ug = std::max(rep.residual_max_ug, g.covariance.residual_max_ug);
    rep.residual_rms_ug = std::max(rep.residual_rms_ug, g.covariance.residual_rms_ug);
    rep.compensation_determined = rep.compensation_determined && g.covariance.compensation_determined;
  }

  // Verdict.
  std::string missing;
  for (const auto& g : rep.groups)
    if (!g.covariance.compensation_determined) missing = g.model + ": " + g.covariance.compensation_note;
  if (!rep.compensation_determined) {
    rep.good_enough = false;
    rep.verdict = "not good enough for this spec: the compensation is not determined (" + missing + ")";
  } else if (!rep.residual_limit_ug) {
    rep.good_enough = true;
    rep.verdict = "no residual limit in the plan ([check] residual_limit_ug): predicted compensation residual max " +
                  input::number_text("%.3g", rep.residual_max_ug) + " µg";
  } else if (rep.residual_max_ug <= *rep.residual_limit_ug) {
    rep.good_enough = true;
    rep.verdict = "good enough for this spec: predicted compensation residual max " +
                  input::number_text("%.3g", rep.residual_max_ug) + " µg <= limit " +
                  input::number_text("%.3g", *rep.residual_limit_ug) + " µg";
  } else {
    rep.good_enough = false;
    rep.verdict = "not good enough for this spec: predicted compensation residual max " +
                  input::number_text("%.3g", rep.residual_max_ug) + " µg > limit " +
                  input::number_text("%.3g", *rep.residual_limit_ug) + " µg";
  }
  return rep;
}

}  // namespace ats::station

// training_session.cpp — per-cycle accumulation and fit for thermal training (see the header).
#include "ats/station/run/training_session.hpp"

#include "ats/fit/thermal_fit.hpp"
#include "ats/station/instruments/positioner.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ats::station {

namespace {

std::vector<std::string> serials_of(const Plan& plan) {
  std::vector<std::string> s;
  for (const auto& d : plan.devices) s.push_back(d.serial);
  return s;
}

const TrainingConfig& training_of(const Plan& plan) {
  if (!plan.training) throw std::invalid_argument("TrainingSession: the plan has no [training] section");
  return *plan.training;
}

}  // namespace

fit::FitOptions fixed_order_fit_options(const Plan& plan, int bias_order, int sf_order, bool k2_and_misalignment) {
  fit::FitOptions o;
  o.t_ref_c = plan.fit.t_ref_c;
  o.lag = plan.fit.use_lag ? fit::LagMode::auto_fit : fit::LagMode::off;
  o.hysteresis = plan.fit.use_hysteresis;
  o.k2_and_misalignment = k2_and_misalignment;
  return fit::with_fixed_orders(o, bias_order, sf_order);
}

fit::FitOptions training_fit_options(const Plan& plan) {
  const TrainingConfig& t = training_of(plan);
  return fixed_order_fit_options(plan, t.bias_order, t.sf_order, /*k2_and_misalignment=*/false);
}

CycleEstimate estimate_cycle(const fit::FitDataset& data, int cycle, const fit::FitOptions& options) {
  CycleEstimate e;
  e.cycle = cycle;
  e.samples = static_cast<int>(data.samples.size());
  if (data.samples.empty()) {
    e.error = "no readings in this cycle";
    return e;
  }
  auto r = fit::fit_thermal_model(data, options);
  if (!r) {
    e.error = "fit failed: " + r.error().message;
    return e;
  }
  const fit::FitResult& f = r.value();
  const fit::Coefficient& b0 = f.bias.front();
  const fit::Coefficient& k1 = f.k1_ref;
  if (b0.status != fit::TermStatus::estimated || !b0.value) {
    e.error = "bias at T_ref not determined: " + b0.reason;
    return e;
  }
  if (k1.status != fit::TermStatus::estimated || !k1.value) {
    e.error = "scale factor at T_ref not determined: " + k1.reason;
    return e;
  }
  e.ok = true;
  e.bias_tref_g = *b0.value;
  e.bias_sigma_g = b0.sigma.value_or(0.0);
  e.k1_tref_ma_per_g = *k1.value;
  e.k1_sigma_ma_per_g = k1.sigma.value_or(0.0);
  return e;
}

TrainingSession::TrainingSession(const Plan& plan, bool resumed)
    : plan_(plan),
      fit_options_(training_fit_options(plan)),
      tracker_(training_of(plan), serials_of(plan), plan.profile.repeat_count),
      first_is_partial_(resumed),
      data_(plan.devices.size()) {
  for (std::size_t i = 0; i < data_.size(); ++i) {
    data_[i].device_serial = plan.devices[i].serial;
    data_[i].output_unit = "mA";
  }
}

std::optional<int> TrainingSession::completed_by(const RunSample& s) const {
  if (finished() || current_cycle_ == 0 || s.cycle <= current_cycle_) return std::nullopt;
  return current_cycle_;
}

void TrainingSession::add(const RunSample& s) {
  if (finished() || s.cycle <= 0) return;
  if (s.cycle != current_cycle_) {
    for (auto& d : data_) d.samples.clear();
    current_cycle_ = s.cycle;
  }
  for (const auto& r : s.readings) {
    if (!r.output_ma || !r.temp_c || !std::isfinite(*r.output_ma) || !std::isfinite(*r.temp_c)) continue;
    const auto idx = static_cast<std::size_t>(r.device_index);
    if (idx >= data_.size()) continue;
    const AxisInputs g = gravity_at_angle(r.position_deg);
    fit::FitSample f;
    f.time_s = s.time_s;
    f.output = *r.output_ma;
    f.input_g = r.a_i_g;
    f.pendulous_g = g.a_p_g;
    f.output_axis_g = g.a_o_g;
    // Internal sensor: the element's temperature; otherwise the fixture (case).
    if (plan_.devices[idx].temp_channel) f.device_temp_c = *r.temp_c;
    f.case_temp_c = *r.temp_c;
    f.run_index = s.cycle;
    data_[idx].samples.push_back(f);
  }
}

CycleOutcome TrainingSession::end_cycle(int cycle, bool last_cycle) {
  std::vector<CycleEstimate> estimates;
  estimates.reserve(data_.size());
  for (auto& d : data_) {
    if (cycle == current_cycle_ && first_is_partial_) {
      CycleEstimate e;
      e.cycle = cycle;
      e.error = "cycle interrupted and resumed: its readings before the resume are not in memory";
      estimates.push_back(e);
    } else if (cycle == current_cycle_) {
      estimates.push_back(estimate_cycle(d, cycle, fit_options_));
    } else {
      CycleEstimate e;
      e.cycle = cycle;
      e.error = "no readings in this cycle";
      estimates.push_back(e);
    }
    d.samples.clear();
  }
  first_is_partial_ = false;
  return tracker_.end_cycle(cycle, std::move(estimates), last_cycle);
}

VerdictCheck TrainingSession::verdict_check(std::size_t index) const {
  const TrainingConfig& c = tracker_.config();
  VerdictCheck v{"training", CheckStatus::not_evaluated, 0.0, static_cast<double>(c.max_cycles), "cycles", ""};
  if (index >= tracker_.latest().size()) {
    v.detail = "no training cycle completed";
    return v;
  }
  const TrainingDecision& d = tracker_.latest()[index];
  char b[200];
  if (d.status == TrainingStatus::settled) {
    v.status = CheckStatus::pass;
    v.value = d.settled_at_cycle;
    std::snprintf(b, sizeof b, "ready: settled at cycle %d (last %d cycles within %.3g µg and %.3g ppm)",
                  d.settled_at_cycle, c.last_n, c.bias_spread_limit_ug, c.sf_spread_limit_ppm);
  } else if (d.status == TrainingStatus::not_settled && !tracker_.concluded()) {
    v.value = d.cycle;
    std::snprintf(b, sizeof b, "not settled, training not concluded: the profile ended after %d of max_cycles = %d "
                  "cycle(s): %s", d.cycle, c.max_cycles,
                  d.estimate.ok ? d.spread.reason.c_str() : d.estimate.error.c_str());
  } else if (d.status == TrainingStatus::not_settled) {
    v.status = CheckStatus::fail;
    v.value = d.cycle;
    std::snprintf(b, sizeof b, "not settled within %d cycle(s): %s", d.cycle,
                  d.estimate.ok ? d.spread.reason.c_str() : d.estimate.error.c_str());
  } else {
    v.value = d.cycle;
    std::snprintf(b, sizeof b, "still training after cycle %d (the run ended before a final decision)", d.cycle);
  }
  v.detail = b;
  return v;
}

}  // namespace ats::station

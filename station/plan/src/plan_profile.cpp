// plan_profile.cpp — [profile], [sampling], [limits], [control], [safe_state],
// and the optional analysis sections [fit], [training], [acceptance], [check].
#include "ats/station/plan/plan_sections.hpp"

#include <algorithm>
#include <cmath>

namespace ats::station::detail {

namespace {

/// Thermal training estimates bias and scale factor per cycle: every device
/// must be read at two or more input-axis angles with different a_i = cos θ.
void check_training_positions(const Plan& plan, PlanErrorSink& sink) {
  constexpr double kSameAxis_g = 1e-6;  // same tolerance as the verdict's estimate
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const auto& pos = plan.devices[i].positions_deg;
    bool two = false;
    for (double p : pos) two = two || std::abs(std::cos(p * M_PI / 180.0) - std::cos(pos.front() * M_PI / 180.0)) > kSameAxis_g;
    if (pos.empty() || two) continue;
    sink.add_at("training", "thermal training needs every device read at two or more input-axis angles with "
                            "different cos θ (e.g. positioner.positions_deg = [0, 180]) to separate bias from scale "
                            "factor; devices[" + std::to_string(i) + "] (\"" + plan.devices[i].serial +
                            "\") is read at one");
    return;  // one message is enough: the cause is the plan's positions
  }
}

const std::vector<std::string> kHoldKeys = {"duration_s"};
const std::vector<std::string> kRampKeys = {"target_c", "rate_c_per_min"};
const std::vector<std::string> kSoakKeys = {"target_c", "stable_rate_c_per_min", "stable_for_s", "max_duration_s"};

void reject_others(TableReader& r, const std::vector<std::string>& own, const char* kind) {
  static const std::vector<std::string> all = {"duration_s", "target_c", "rate_c_per_min", "stable_rate_c_per_min",
                                               "stable_for_s", "max_duration_s"};
  for (const auto& k : all) {
    if (std::find(own.begin(), own.end(), k) != own.end()) continue;
    std::string applies;
    if (std::find(kHoldKeys.begin(), kHoldKeys.end(), k) != kHoldKeys.end()) applies += "hold";
    if (std::find(kRampKeys.begin(), kRampKeys.end(), k) != kRampKeys.end()) applies += applies.empty() ? "ramp" : "/ramp";
    if (std::find(kSoakKeys.begin(), kSoakKeys.end(), k) != kSoakKeys.end()) applies += applies.empty() ? "soak" : "/soak";
    r.reject(k, "not used by kind = \"" + std::string(kind) + "\" (applies to " + applies + ")");
  }
}

}  // namespace

bool read_profile(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("profile", true);
  if (!t) return false;
  TableReader r(*t, "profile", sink);
  thermal::ProfileSpec& p = plan.profile;
  p.start_temp_c = r.number_or("start_temp_c", 20.0, temperature_rule());
  p.repeat_count = r.integer_or("repeat_count", 1, int_in_range("a number of cycles", 1, 1000));
  const auto segs = r.table_array("segments", true);
  double current_c = p.start_temp_c;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    if (!segs[i]) continue;
    const std::string prefix = "profile.segments[" + std::to_string(i) + "]";
    TableReader s(*segs[i], prefix, sink);
    thermal::SegmentSpec seg;
    seg.label = s.string("label", "a label string", true).value_or("");
    std::optional<std::size_t> kind;
    if (!s.has("kind")) {
      s.allow("kind");
      s.missing("kind", "one of \"hold\", \"ramp\", \"soak\"");
    } else {
      kind = s.choice("kind", {"hold", "ramp", "soak"});
    }
    if (!kind) {  // unknown kind: accept any segment key, report nothing more
      for (const auto& k : {"duration_s", "target_c", "rate_c_per_min", "stable_rate_c_per_min", "stable_for_s",
                            "max_duration_s"})
        s.allow(k);
      s.finish();
      p.segments.push_back(seg);
      continue;
    }
    if (*kind == 0) {
      seg.kind = thermal::SegmentKind::hold;
      seg.target_c = current_c;
      seg.duration_s = s.required_number("duration_s", positive("a duration in s")).value_or(0.0);
      reject_others(s, kHoldKeys, "hold");
    } else if (*kind == 1) {
      seg.kind = thermal::SegmentKind::ramp;
      seg.target_c = s.required_number("target_c", temperature_rule()).value_or(current_c);
      seg.rate_c_per_min = s.required_number("rate_c_per_min", positive("a rate in °C/min")).value_or(0.0);
      reject_others(s, kRampKeys, "ramp");
    } else {
      seg.kind = thermal::SegmentKind::soak;
      seg.target_c = s.number_or("target_c", current_c, temperature_rule());
      seg.stable_rate_c_per_min =
          s.number_or("stable_rate_c_per_min", 0.05, positive("a rate in °C/min"));
      seg.stable_for_s = s.number_or("stable_for_s", 600.0, positive("a duration in s"));
      seg.max_duration_s = s.number_or("max_duration_s", 7200.0, positive("a duration in s"));
      if (seg.max_duration_s < seg.stable_for_s)
        sink.add_at(prefix + ".max_duration_s", "expected a duration in s >= stable_for_s (" +
                                                     std::to_string(static_cast<long long>(seg.stable_for_s)) +
                                                     " s), got " +
                                                     std::to_string(static_cast<long long>(seg.max_duration_s)));
      reject_others(s, kSoakKeys, "soak");
    }
    s.finish();
    current_c = seg.target_c;
    p.segments.push_back(seg);
  }
  r.finish();
  return sink.clean_since(before);
}

bool read_sampling(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("sampling", true);
  if (!t) return false;
  TableReader r(*t, "sampling", sink);
  plan.interval_s = r.required_number("interval_s", in_range("a sampling interval in s", 0.1, 3600.0)).value_or(0.0);
  r.finish();
  return sink.clean_since(before);
}

bool read_limits(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  // Hard limits have no defaults: a safety limit must be written in the plan.
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("limits", true);
  if (!t) return false;
  TableReader r(*t, "limits", sink);
  thermal::ThermalLimits& l = plan.limits;
  l.min_air_temp_c = r.required_number("min_air_temp_c", temperature_rule()).value_or(l.min_air_temp_c);
  l.max_air_temp_c = r.required_number("max_air_temp_c", temperature_rule()).value_or(l.max_air_temp_c);
  l.min_dut_temp_c = r.required_number("min_dut_temp_c", temperature_rule()).value_or(l.min_dut_temp_c);
  l.max_dut_temp_c = r.required_number("max_dut_temp_c", temperature_rule()).value_or(l.max_dut_temp_c);
  l.max_rate_c_per_min =
      r.required_number("max_rate_c_per_min", in_range("a rate in °C/min", 0.001, 60.0)).value_or(l.max_rate_c_per_min);
  NumberRule diff = positive("a temperature difference in °C");
  diff.max = 200.0;
  l.max_air_dut_diff_c = r.required_number("max_air_dut_diff_c", diff).value_or(l.max_air_dut_diff_c);
  r.finish();
  return sink.clean_since(before);
}

bool read_control(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("control", false);
  if (!t) return true;
  TableReader r(*t, "control", sink);
  if (auto m = r.choice("mode", {"cascade", "air_following"}))
    plan.control_mode = *m == 0 ? thermal::ControlMode::cascade : thermal::ControlMode::air_following;
  r.finish();
  return sink.clean_since(before);
}

bool read_safe_state(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("safe_state", false);
  if (!t) return true;
  TableReader r(*t, "safe_state", sink);
  thermal::SafeStateSpec& s = plan.safe_state;
  if (auto a = r.choice("action", {"go_to_safe_temp", "hold"}))
    s.action = *a == 0 ? thermal::SafeAction::go_to_safe_temp : thermal::SafeAction::hold;
  s.safe_temp_c = r.number_or("safe_temp_c", 20.0, temperature_rule());
  s.safe_hold_s = r.number_or("safe_hold_s", 600.0, positive("a duration in s"));
  s.resume_when_clear = r.boolean_or("resume_when_clear", true);
  if (auto h = r.choice("on_stop", {"hold_device_temp", "safe_temp", "stop_chamber"}))
    s.on_stop = *h == 0 ? thermal::StopHold::device_temp
                        : (*h == 1 ? thermal::StopHold::safe_temp : thermal::StopHold::stop_chamber);
  r.finish();
  return sink.clean_since(before);
}

bool read_analysis_sections(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  if (const toml::table* t = root.sub_table("fit", false)) {
    TableReader r(*t, "fit", sink);
    FitConfig& f = plan.fit;
    f.t_ref_c = r.number_or("t_ref_c", 25.0, temperature_rule());
    f.max_bias_order = r.integer_or("max_bias_order", 3, int_in_range("a polynomial order", 0, 5));
    f.max_sf_order = r.integer_or("max_sf_order", 2, int_in_range("a polynomial order", 0, 5));
    f.use_lag = r.boolean_or("use_lag", false);
    f.use_hysteresis = r.boolean_or("use_hysteresis", false);
    f.temp_noise_c = r.number_or("temp_noise_c", 0.01, non_negative("a temperature noise in °C rms"));
    r.finish();
  }
  if (const toml::table* t = root.sub_table("training", false)) {
    const std::size_t training_before = sink.count();
    TableReader r(*t, "training", sink);
    TrainingConfig c;
    c.max_cycles = r.integer_or("max_cycles", 10, int_in_range("a number of cycles", 1, 1000));
    c.last_n = r.integer_or("last_n", 3, int_in_range("a number of cycles", 2, 1000));
    c.bias_spread_limit_ug = r.number_or("bias_spread_limit_ug", 10.0, positive("a bias spread in µg"));
    c.sf_spread_limit_ppm = r.number_or("sf_spread_limit_ppm", 10.0, positive("a scale-factor spread in ppm"));
    c.stop_early = r.boolean_or("stop_early", true);
    c.bias_order = r.integer_or("bias_order", 2, int_in_range("a polynomial order of the per-cycle fit", 0, 3));
    c.sf_order = r.integer_or("sf_order", 1, int_in_range("a polynomial order of the per-cycle fit", 0, 2));
    if (c.last_n > c.max_cycles)
      sink.add_at("training.last_n", "expected a number of cycles <= max_cycles (" + std::to_string(c.max_cycles) +
                                         "), got " + std::to_string(c.last_n));
    r.finish();
    if (sink.clean_since(training_before)) check_training_positions(plan, sink);  // one mistake, one message
    plan.training = c;
  }
  if (const toml::table* t = root.sub_table("acceptance", false)) {
    TableReader r(*t, "acceptance", sink);
    AcceptanceLimits a;
    a.max_abs_bias_mg = r.number_or("max_abs_bias_mg", 5.0, positive("a bias in mg"));
    a.max_bias_tc_ug_per_c = r.number_or("max_bias_tc_ug_per_c", 50.0, positive("a bias TC in µg/°C"));
    a.max_sf_tc_ppm_per_c = r.number_or("max_sf_tc_ppm_per_c", 300.0, positive("a scale-factor TC in ppm/°C"));
    a.max_residual_ug = r.number_or("max_residual_ug", 20.0, positive("a residual in µg"));
    a.max_noise_ug = r.number_or("max_noise_ug", 20.0, positive("a noise in µg rms"));
    r.finish();
    plan.acceptance = a;
  }
  if (const toml::table* t = root.sub_table("check", false)) {
    TableReader r(*t, "check", sink);
    CheckConfig c;
    c.noise_ug = r.number_or("noise_ug", 5.0, positive("a noise in µg rms"));
    c.temp_noise_c = r.number_or("temp_noise_c", 0.01, positive("a temperature noise in °C rms"));
    c.residual_limit_ug = r.number_or("residual_limit_ug", 2.0, positive("a residual in µg"));
    r.finish();
    plan.check = c;
  }
  return sink.clean_since(before);
}

}  // namespace ats::station::detail

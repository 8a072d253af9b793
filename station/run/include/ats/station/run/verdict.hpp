// verdict.hpp — the end-of-run verdict per device against the plan's limits.
//
// Pure evaluation over the readings a run collected (no I/O). Checks, each
// pass / fail / not_evaluated, in this order:
//
//  1. completeness   valid readings / expected readings >= min_completeness
//                    (expected = samples taken × positions of the device; a
//                    reading is invalid when the scanner gave none / overload).
//                    Below it the check is not_evaluated (the device gets
//                    inconclusive, not fail): missing readings do not show the
//                    unit is bad, they leave it unjudged.
//  2. temp_band      every device-temperature reading inside the plan's hard
//                    limits [min_dut_temp_c, max_dut_temp_c].
//  3. acceptance     only when the plan has an [acceptance] section. A
//                    preliminary linear least-squares fit of the model of
//                    DOMAIN.md, without K2, misalignment, lag and hysteresis:
//
//        output_ma = Σ_{k=0..n+m} c_k ΔT^k  +  a_i · Σ_{j=0..m} d_j ΔT^j,   ΔT = T − T_ref
//
//      which is K1(T)·(K0(T) + a_i) expanded, so
//        K1_ref = d_0,  s_j = d_j / d_0,  b_0 = c_0 / d_0,  b_1 = (c_1 − b_0 s_1 d_0) / d_0.
//      Needs readings at >= 2 distinct a_i (else not_evaluated: bias and scale
//      factor cannot be separated). Then:
//        abs_bias    |b_0|             <= max_abs_bias_mg
//        bias_tc     |b_1|             <= max_bias_tc_ug_per_c
//        sf_tc       |s_1|             <= max_sf_tc_ppm_per_c
//        residual    rms(r) / K1_ref   <= max_residual_ug        (r: fit residuals, mA)
//        noise       sqrt(Σ(r_k − r_{k−1})² / (2(N−1))) / K1_ref <= max_noise_ug
//                    over successive readings at the same angle (differences
//                    remove the slow thermal part left in the residuals).
//      The compensation fit (`ats fit`) supersedes these numbers; this is the
//      station's go / no-go at the end of the run.
//
// Overall: fail if any check fails; inconclusive if none fails but one was
// not evaluated; pass otherwise.
#pragma once

#include "ats/station/plan/plan.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// One reading of one device at one position.
struct DeviceReading {
  double temp_c = 0.0;     ///< device temperature (internal sensor, else fixture), °C
  double a_i_g = 0.0;      ///< input-axis acceleration, g (cos θ of the positioner angle)
  double output_ma = 0.0;  ///< output current, mA (volts / load_ohm · 1000)
  bool valid = true;       ///< false: the scanner gave no usable value
};

/// Everything the verdict needs about one device.
struct DeviceData {
  std::string serial;
  std::vector<DeviceReading> readings;  ///< in time order
  std::size_t expected_readings = 0;    ///< samples taken × the device's positions
};

struct VerdictOptions {
  /// Fraction of expected readings that must be valid. 0.99: one reading in a
  /// hundred may be lost to a crash (the last second before it) or a glitch.
  double min_completeness = 0.99;
  double min_dut_temp_c = -42.0;  ///< from the plan's limits
  double max_dut_temp_c = 72.0;
  double t_ref_c = 25.0;          ///< from the plan's [fit]
  int bias_order = 3;             ///< n
  int sf_order = 2;               ///< m
  std::optional<AcceptanceLimits> acceptance;
};

/// Options from a plan (limits, fit orders capped at 3 / 2 for the preliminary fit, acceptance).
VerdictOptions verdict_options_from_plan(const Plan& plan);

enum class CheckStatus { pass, fail, not_evaluated };
enum class OverallVerdict { pass, fail, inconclusive };

std::string to_string(CheckStatus s);
std::string to_string(OverallVerdict v);

struct VerdictCheck {
  std::string name;    ///< completeness, temp_band, abs_bias, bias_tc, sf_tc, residual, noise
  CheckStatus status = CheckStatus::not_evaluated;
  double value = 0.0;  ///< measured, in `unit`
  double limit = 0.0;  ///< limit, in `unit`
  std::string unit;    ///< "fraction", "mg", "ug_per_c", "ppm_per_c", "ug", "readings"
  std::string detail;  ///< one line for the operator
};

/// Preliminary model coefficients (see file comment).
struct LinearEstimate {
  double k1_ref_ma_per_g = 0.0;
  double bias_g = 0.0;            ///< b_0
  double bias_tc_g_per_c = 0.0;   ///< b_1
  double sf_tc_per_c = 0.0;       ///< s_1
  double residual_ug = 0.0;
  double noise_ug = 0.0;
};

struct DeviceVerdict {
  std::string serial;
  OverallVerdict overall = OverallVerdict::inconclusive;
  std::vector<VerdictCheck> checks;
  std::optional<LinearEstimate> estimate;
};

/// Overall from checks: fail if any fails, inconclusive if none fails but one
/// was not evaluated, pass otherwise. Used again after the engine appends the
/// "training" check of a plan with [training] (training_session.hpp).
OverallVerdict overall_of(const std::vector<VerdictCheck>& checks);

/// Evaluate one device. Never throws for data (empty data → completeness not evaluated).
DeviceVerdict evaluate_device(const DeviceData& data, const VerdictOptions& options);

/// Least-squares fit of the model in the file comment; nullopt when there are
/// fewer than two distinct a_i, too few valid readings for the parameters, or
/// the system is singular.
std::optional<LinearEstimate> estimate_linear_model(const std::vector<DeviceReading>& readings,
                                                    double t_ref_c, int bias_order, int sf_order);

/// "PASS  SN123  completeness pass  temp_band pass  …" — one line per device;
/// a failed check and the training check carry their detail in parentheses.
std::string format_verdict_line(const DeviceVerdict& v);

}  // namespace ats::station

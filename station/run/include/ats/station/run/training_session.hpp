// training_session.hpp — thermal training inside a run: the engine's per-device
// accumulator of the cycle in progress, the per-cycle fit, and the rule
// (training.hpp) after each completed cycle. Used by RunEngine when the plan
// has a [training] section; no I/O (the engine records the events).
//
// Per-cycle estimate (one device, the readings whose sample carries cycle k):
// the compensation fit of ats::fit (fit_thermal_model, model in
// fit/fit_types.hpp) on that cycle alone, with FIXED low orders
// (training.bias_order n, training.sf_order m), T_ref = fit.t_ref_c, no K2 /
// misalignment terms, hysteresis and lag as in [fit]:
//     output = K1(T)·(K0(T) + a_i) [+ K1_ref·h·branch],   K0(T_ref) = b_0,  K1(T_ref) = K1_ref
// b_0 and K1_ref with their 1σ (Ceres covariance × SSR/dof) are the cycle's
// bias and scale factor at T_ref. What the fit cannot represent (higher
// orders, hysteresis shape) repeats from cycle to cycle and cancels in the
// spread; what differs between cycles is what training is about.
//
// Memory: readings of the cycle in progress only (one fit::FitSample each),
// dropped once the cycle is evaluated. Cost: one small fit per device per cycle.
#pragma once

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/run/run_sample.hpp"
#include "ats/station/run/training.hpp"
#include "ats/station/run/verdict.hpp"

#include <optional>
#include <vector>

namespace ats::station {

/// The plan's [fit] at fixed orders: T_ref = fit.t_ref_c, order selection fixed with
/// n = bias_order, m = sf_order, lag auto_fit when fit.use_lag (else off), hysteresis
/// as fit.use_hysteresis, the K2 / misalignment terms as `k2_and_misalignment`; every
/// other option at its default. What the per-cycle training fit and `ats plan check`
/// (plan_check_fit_options) both start from.
fit::FitOptions fixed_order_fit_options(const Plan& plan, int bias_order, int sf_order, bool k2_and_misalignment);

/// Options of the per-cycle fit for a plan (see file comment): fixed_order_fit_options
/// with training.bias_order, training.sf_order and no K2 / misalignment terms.
fit::FitOptions training_fit_options(const Plan& plan);

/// Fit one device's readings of one cycle; ok = false with the reason when the
/// fit fails or b_0 / K1_ref are not determined (e.g. one orientation only).
CycleEstimate estimate_cycle(const fit::FitDataset& cycle_data, int cycle, const fit::FitOptions& options);

class TrainingSession {
 public:
  /// Throws std::invalid_argument when plan.training is not set (programmer error).
  /// `resumed`: the run continues a stored one, so the first cycle seen is
  /// only a part (the readings before the resume are not in memory): it gets
  /// no estimate, and cycles before it are not known to the rule.
  explicit TrainingSession(const Plan& plan, bool resumed = false);

  /// The cycle being accumulated when `sample` belongs to a later cycle (that
  /// one is complete: evaluate it with end_cycle before add()); else nullopt.
  std::optional<int> completed_by(const RunSample& sample) const;
  /// Keep the sample's valid readings for its cycle (cycle 0 — before the
  /// profile — is ignored).
  void add(const RunSample& sample);
  /// Cycle whose readings are held and not yet evaluated (0: none).
  int pending_cycle() const { return finished() ? 0 : current_cycle_; }

  /// Fit every device on the held readings of `cycle`, apply the rule, drop
  /// the readings. `last_cycle`: the profile ends with this cycle.
  CycleOutcome end_cycle(int cycle, bool last_cycle);

  bool finished() const { return tracker_.finished(); }
  const TrainingTracker& tracker() const { return tracker_; }

  /// The verdict check "training" of device `index` (plan order):
  ///   settled → pass (value = cycle it settled at, limit = max_cycles, unit "cycles"),
  ///   not settled when training concluded (max_cycles) → fail,
  ///   not settled because the profile ran out of cycles first, or no decision yet → not_evaluated.
  VerdictCheck verdict_check(std::size_t index) const;

 private:
  const Plan& plan_;
  fit::FitOptions fit_options_;
  TrainingTracker tracker_;
  int current_cycle_ = 0;
  bool first_is_partial_ = false;  ///< resumed: the first cycle seen lacks its start
  std::vector<fit::FitDataset> data_;  ///< per device, the cycle in progress
};

}  // namespace ats::station

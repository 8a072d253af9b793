// training.hpp — thermal training (technological adjustment): the rule that
// says when a unit has settled, on per-cycle values of bias and scale factor
// at T_ref. Pure logic, no I/O (the engine side is training_session.hpp).
//
// After every completed cycle k each device gets one estimate of
//     b(k)  = K0(T_ref) in cycle k, g           (bias at T_ref)
//     K(k)  = K1(T_ref) in cycle k, mA/g        (scale factor at T_ref)
// Over the window W = the last N cycles {k−N+1, …, k} (N = training.last_n),
// the spread is the run-to-run repeatability of DOMAIN.md "Stability
// conventions", the sample standard deviation (n − 1):
//     bias_spread_ug = std_W(b) · 1e6
//     sf_spread_ppm  = std_W(K) / mean_W(K) · 1e6
// The unit is settled at cycle k when k ≥ N, every cycle of W has an
// estimate, bias_spread_ug ≤ bias_spread_limit_ug and sf_spread_ppm ≤
// sf_spread_limit_ppm (both limits inclusive). Settled is latched: the unit is
// "ready" from the first such cycle on (later windows are still reported).
// A unit that has not settled after the final cycle (max_cycles, or the
// profile's last cycle when that comes first, or the cycle at which the run
// stops) is "not settled".
//
// Run decision after cycle k (TrainingTracker::end_cycle):
//     stop  when every unit is settled and stop_early,
//           or k ≥ max_cycles (training is over whatever the units did);
//     else  continue (the profile's own end finishes the run as usual).
#pragma once

#include "ats/station/plan/plan.hpp"

#include <optional>
#include <string>
#include <vector>

namespace ats::station {

/// Bias and scale factor at T_ref of one device in one cycle, with 1σ.
struct CycleEstimate {
  int cycle = 0;                  ///< 1-based cycle number
  bool ok = false;                ///< false: no estimate (see error)
  double bias_tref_g = 0.0;       ///< K0(T_ref), g
  double bias_sigma_g = 0.0;      ///< 1σ, g
  double k1_tref_ma_per_g = 0.0;  ///< K1(T_ref), mA/g (output unit per g)
  double k1_sigma_ma_per_g = 0.0; ///< 1σ, mA/g
  int samples = 0;                ///< readings the estimate used
  std::string error;              ///< why there is no estimate (one line)
};

/// Spreads over the window ending at the last value of a history.
struct TrainingSpread {
  bool evaluated = false;       ///< false: fewer than N cycles, or a cycle of W without estimate
  int n_used = 0;               ///< cycles in the window (N when evaluated)
  int first_cycle = 0;          ///< first cycle of the window
  double bias_spread_ug = 0.0;  ///< sample std of b over W, µg
  double sf_spread_ppm = 0.0;   ///< sample std of K over W / mean, ppm
  bool within_limits = false;   ///< evaluated and both spreads ≤ their limits
  std::string reason;           ///< one line: why not evaluated, or which limit failed
};

/// The rule on one device's history (one estimate per cycle, in cycle order,
/// the last one being the cycle just completed). Never throws.
TrainingSpread training_spread(const std::vector<CycleEstimate>& history, const TrainingConfig& config);

enum class TrainingStatus {
  training,     ///< not settled yet, more cycles to come
  settled,      ///< ready: settled at settled_at_cycle
  not_settled,  ///< final: did not settle within the cycles run
};
std::string to_string(TrainingStatus status);  ///< "training", "settled", "not_settled"

/// One device after one cycle: the numbers and the decision.
struct TrainingDecision {
  std::string serial;
  int cycle = 0;
  CycleEstimate estimate;        ///< this cycle's values
  TrainingSpread spread;         ///< window ending at this cycle
  TrainingStatus status = TrainingStatus::training;
  int settled_at_cycle = 0;      ///< first cycle at which the rule held (0 = never)
};

/// What the run does after a cycle.
struct CycleOutcome {
  int cycle = 0;
  std::vector<TrainingDecision> devices;  ///< plan order
  bool final_cycle = false;  ///< no more training decisions follow
  bool stop = false;         ///< the engine ends the run after this cycle (see file comment)
  /// Training reached its end by the rule (every unit settled, or max_cycles):
  /// false when the profile ran out of cycles first — then "not settled"
  /// means "not settled in the cycles the profile had", not a failed unit.
  bool concluded = false;
  std::string reason;        ///< one line: why stop / continue
};

/// Keeps every device's history and applies the rule after each cycle.
class TrainingTracker {
 public:
  /// `serials` in plan order; `profile_cycles` = the profile's repeat_count.
  TrainingTracker(TrainingConfig config, std::vector<std::string> serials, int profile_cycles);

  /// Record cycle `cycle`'s estimates (one per device, plan order; a missing
  /// or failed one counts as "no estimate") and decide. Cycles must be
  /// increasing (a repeated or earlier cycle is a programmer error:
  /// std::invalid_argument). `last_cycle` true: the run ends after this cycle
  /// whatever the rule says (profile complete), so it is final.
  CycleOutcome end_cycle(int cycle, std::vector<CycleEstimate> estimates, bool last_cycle = false);

  /// Latest decision per device (plan order); empty before the first cycle.
  const std::vector<TrainingDecision>& latest() const { return latest_; }
  const TrainingConfig& config() const { return config_; }
  int last_cycle() const { return last_cycle_; }
  bool finished() const { return finished_; }
  /// The final outcome was concluded (see CycleOutcome::concluded).
  bool concluded() const { return concluded_; }

 private:
  TrainingConfig config_;
  std::vector<std::string> serials_;
  int profile_cycles_;
  std::vector<std::vector<CycleEstimate>> history_;
  std::vector<TrainingDecision> latest_;
  int last_cycle_ = 0;
  bool finished_ = false;
  bool concluded_ = false;
};

/// One JSON object (one line) with a device's numbers after a cycle — the
/// detail_json of its 'training' event (keys in docs/training.md).
std::string training_decision_json(const TrainingDecision& d, const TrainingConfig& config);
/// The run decision after a cycle — detail_json of the summary 'training' event.
std::string cycle_outcome_json(const CycleOutcome& o, const TrainingConfig& config);
/// "SIM-0001 cycle 4: bias spread 2.31 µg ≤ 5, SF spread 3.02 ppm ≤ 8 → ready (settled at cycle 4)".
std::string format_training_line(const TrainingDecision& d, const TrainingConfig& config);

}  // namespace ats::station

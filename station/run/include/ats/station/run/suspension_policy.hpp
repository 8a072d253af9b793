// suspension_policy.hpp — when a suspended run gives up (pure logic, no I/O).
//
// The engine tells the policy when a suspension begins and ends (run-clock
// seconds); the policy says when to abort instead of waiting on:
//
//   too many:   a suspension beginning at t with
//                   #{ t_i : t − t_i < 3600 s }  >  max_suspensions_per_hour
//               (t_i every suspension begun so far, this one included);
//   too long:   a suspension begun at t_s still not cleared at
//                   t  >  t_s + recover_within_s.
//
// How long the condition must hold clear before the run resumes
// (plan recovery.clear_for_s) is applied by the ProfileRunner
// (RunnerConfig::resume_after_clear_s); the policy does not wait, it judges.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <string>

namespace ats::station {

struct SuspensionLimits {
  int max_suspensions_per_hour = 5;
  double recover_within_s = 600.0;
};

class SuspensionPolicy {
 public:
  /// The window of the "too many" rule, s.
  static constexpr double kWindow_s = 3600.0;

  explicit SuspensionPolicy(SuspensionLimits limits) : limits_(limits) {}

  /// A suspension begins at `t_s`. Returns why the run must abort when it is
  /// one too many within the window, else nullopt.
  std::optional<std::string> on_suspended(double t_s);
  /// The suspension in progress cleared at `t_s`.
  void on_cleared(double t_s);
  /// While suspended: why the run must abort when the suspension has lasted
  /// longer than recover_within_s at `t_s`, else nullopt.
  std::optional<std::string> check(double t_s) const;

  std::optional<double> suspended_since_s() const { return since_s_; }
  /// Suspensions begun so far.
  std::size_t count() const { return total_; }

 private:
  SuspensionLimits limits_;
  std::deque<double> begun_s_;  ///< begin times within the window
  std::optional<double> since_s_;
  std::size_t total_ = 0;
};

}  // namespace ats::station

// term_plan.hpp — internal: which terms the fit estimates before it solves, and why not the
// others. Shared by the fit (thermal_fit.cpp) and its planned covariance (plan_covariance.cpp)
// so both start from the same plan.
#pragma once

#include <array>
#include <string>

#include "ats/fit/fit_types.hpp"
#include "param_layout.hpp"
#include "prepared.hpp"

namespace ats::fit::detail {

/// Status of every parameter and, when not estimated, the reason.
struct TermPlan {
  std::array<TermStatus, kNumParams> status{};
  std::array<std::string, kNumParams> why{};
  void set(int id, TermStatus s, std::string w = {}) {
    status[id] = s;
    why[id] = std::move(w);
  }
  bool free(int id) const { return status[id] == TermStatus::estimated; }
};

/// The plan from the data checks and the options: every b_k estimated; K1 and s_k when the
/// orientations determine the scale factor; b_k, s_k (k ≥ 1) undetermined without a
/// temperature span; K2, δo, δp, h, c estimated, undetermined or switched off; τ not
/// modelled with a device sensor, lag off or τ fixed, else as the checks allow.
TermPlan initial_term_plan(const DataChecks& chk, const FitOptions& opt, bool device_sensor);

}  // namespace ats::fit::detail

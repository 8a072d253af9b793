// temperature_rate.hpp — dT/dt of a temperature series and the thermal branch its rate puts
// a reading on (heating, cooling, soak), with the fit's window and deadband (fit_types.hpp:
// FitOptions::rate_window_s, FitOptions::rate_deadband_c_per_min). For displays and soak
// searches; the fit's own hysteresis branch is judged on the model temperature before and
// after each sample (fit/src/prepared.cpp set_rate_and_branch).
//
//   rate_i = (T_hi − T_lo) / (t_hi − t_lo) · 60  °C/min,
//   lo = first j with t_j ≥ t_i − window_s,  hi = last j with t_j ≤ t_i + window_s
//   (central difference, one-sided where the window passes an end; 0 when t_hi = t_lo)
//
//   branch_i = +1 heating (rate_i > deadband), −1 cooling (rate_i < −deadband), 0 soak.
#pragma once

#include <vector>

namespace ats::fit {

/// Rate of temp_c over time_s (ascending), °C/min. Sizes must match (programmer error
/// otherwise: throws std::invalid_argument). Empty input gives an empty result.
std::vector<double> central_rate_c_per_min(const std::vector<double>& time_s, const std::vector<double>& temp_c,
                                           double window_s);

/// +1, −1 or 0 as above (deadband ≥ 0, °C/min).
int thermal_branch(double rate_c_per_min, double deadband_c_per_min);

}  // namespace ats::fit

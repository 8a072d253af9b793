// sim_thermal_cycles.hpp — how many thermal cycles a simulated unit has been through.
//
// Thermal training settles a unit by cycling it: its bias and scale factor
// scatter from one cycle to the next less and less (SimAccelerometer::start_run(n)
// gives cycle n's values). The virtual rig cannot see the station's cycle
// counter — it only serves a chamber and instruments — so it counts what the
// unit itself went through, from its case temperature:
//
//   armed    once the unit has been within reach_c of the profile's hottest and
//            coldest targets and is back within reach_c / 3 of the start temperature;
//   new cycle when, armed, it departs from the start temperature by more than
//            reach_c (the next excursion has begun; an end-of-ramp overshoot
//            smaller than reach_c does not count).
//
// Counting at the departure, not at the return, keeps the end-of-cycle soak or
// hold with the cycle it belongs to: only the first reach_c of the next cycle's
// first ramp is read with the previous cycle's values.
#pragma once

#include "ats/thermal/profile_spec.hpp"

#include <optional>

namespace ats::station {

class ThermalCycleCounter {
 public:
  /// Temperatures in °C; needs reach_c > 0 and cold_c + 2·reach_c < start < hot_c − 2·reach_c
  /// (programmer error otherwise: std::invalid_argument).
  ThermalCycleCounter(double start_temp_c, double hot_c, double cold_c, double reach_c);

  /// Feed one case temperature, °C, in time order. True when this reading starts
  /// a new cycle (cycles() has just gone up by one).
  bool update(double case_temp_c);
  /// Completed cycles so far (0 during the first).
  int cycles() const { return cycles_; }

 private:
  double start_c_, hot_c_, cold_c_, reach_c_;
  bool seen_hot_ = false, seen_cold_ = false, armed_ = false;
  int cycles_ = 0;
};

/// A counter for one cycle of `profile`: hot/cold = the highest/lowest ramp and
/// soak targets, reach_c = min(3 °C, 15 % of their span).
/// nullopt when the profile has a single cycle or never goes both above and
/// below its start temperature by more than 2·reach_c (nothing to count).
std::optional<ThermalCycleCounter> cycle_counter_for(const thermal::ProfileSpec& profile);

}  // namespace ats::station

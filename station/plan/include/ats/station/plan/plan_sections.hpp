// plan_sections.hpp — the plan loader's parts (internal to ats_station).
//
// load_plan() (plan_load.cpp) reads each top-level section with one of these
// functions, then runs the cross-field checks. Each reader fills its part of
// the Plan, records its errors in the sink and returns true when the section
// was read without error (cross-field checks only use sections that are ok,
// so one mistake is reported once, not again as a consequence).
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_toml_reader.hpp"
#include "ats/thermal/register_map.hpp"

#include <optional>

namespace ats::station::detail {

/// Which sections were read without error (the cross-field checks use them).
struct SectionsOk {
  /// The chamber's register map as read_chamber() loaded it (absent when it did not load).
  std::optional<thermal::RegisterMap> chamber_map;
  bool station = false;
  bool chamber = false;
  bool scanner = false;
  bool positioner = false;
  bool devices = false;
  bool profile = false;
  bool sampling = false;
  bool limits = false;
  bool control = false;
  bool safe_state = false;
  bool fit = false;
};

bool read_station(TableReader& root, Plan& plan, PlanErrorSink& sink);
/// Also loads the register map into `ok.chamber_map` (the encoding checks of check_plan use it).
bool read_chamber(TableReader& root, Plan& plan, const PlanLoadOptions& options, PlanErrorSink& sink,
                  SectionsOk& ok);
bool read_scanner(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_positioner(TableReader& root, Plan& plan, PlanErrorSink& sink);
/// Needs the positioner already read (positions default to its angles).
bool read_devices(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_profile(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_sampling(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_limits(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_control(TableReader& root, Plan& plan, PlanErrorSink& sink);
bool read_safe_state(TableReader& root, Plan& plan, PlanErrorSink& sink);
/// Needs [safe_state] already read (recover_within_s defaults to safe_hold_s).
bool read_recovery(TableReader& root, Plan& plan, PlanErrorSink& sink);
/// [fit], [training], [acceptance], [check].
bool read_analysis_sections(TableReader& root, Plan& plan, PlanErrorSink& sink);

/// Cross-field checks: limits consistent, targets inside limits, rates within
/// max rate, the air limits, safe temperature and max rate encodable in the register
/// map's setpoint / ramp-rate registers, unique serials and channels (that exist on
/// the scanner), scan list, cascade has a device temperature, sampling interval feasible. Fills scanner.channels from the
/// channels the plan reads when the plan gives no scan list.
void check_plan(Plan& plan, const SectionsOk& ok, PlanErrorSink& sink);

/// `baud` of the table `r` (default `fallback`): one of the serial-line rates the drivers
/// set (kSerialBaudRates, instrument_settings.hpp); another value is an error at the key.
int read_baud(TableReader& r, int fallback);

/// Common rules, so every temperature reads the same in messages.
NumberRule temperature_rule();    ///< "a temperature in °C" in [-100, 200]
NumberRule channel_rule();        ///< "a scanner channel number" in [101, 340] (existence: check_plan)
NumberRule angle_rule();          ///< "an angle in degrees" in [-360, 360]

}  // namespace ats::station::detail

// run_session.hpp — open everything a run needs from a plan: the chamber
// link, the scanner, the positioner and the clock (real, or the virtual
// rig's stepped / scaled time). Used by `ats run`, the e2e tests and the bench.
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/thermal/chamber.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/link_config.hpp"
#include "ats/thermal/error.hpp"

#include <memory>
#include <optional>
#include <string>

namespace ats::station {

enum class ClockChoice {
  automatic,  ///< the rig's time when the chamber endpoint answers the simulator control block, else real
  real,       ///< wall time (production)
  rig,        ///< the rig's time; fatal when no rig answers
};

struct StationLinks {
  std::unique_ptr<thermal::Chamber> chamber;
  std::unique_ptr<Scanner> scanner;
  std::unique_ptr<Positioner> positioner;  ///< null when the plan has none
  std::unique_ptr<thermal::Clock> clock;
  std::string clock_name;                  ///< "real", "rig-stepped", "rig-scaled x600"
  /// EngineOptions::wait_slice_s for this clock, clock seconds: 0.2 s of wall
  /// time (× the scale on scaled time); 0 = whole intervals (stepped time
  /// waits cost nothing but an advance each).
  double wait_slice_s = 0.2;
};

/// An ESPEC chamber's LineLink endpoint: its serial device, or "tcp://host:port".
std::string espec_endpoint(const Plan& plan);

/// Connect chamber, scanner (*IDN?), positioner and pick the clock.
/// The chamber link uses all of the plan's [chamber] link settings
/// (link_config(plan.chamber), plan_chamber.hpp: timeouts, retries, back-off).
/// The chamber is Modbus (register map) or ESPEC (protocol file), as the
/// plan's [chamber] says; a rig is found by its simulator control block
/// (Modbus) or its answer to SIM? (ESPEC, sim_espec_server.hpp).
/// `chamber_override` replaces the plan's Modbus chamber endpoint (tests, rigs
/// on a free port); fatal with an ESPEC chamber.
/// Fails (message naming the device / endpoint) without leaving anything open.
[[nodiscard]] thermal::Status open_station_links(const Plan& plan, ClockChoice clock, const std::optional<thermal::ModbusEndpoint>& chamber_override,
                                                 StationLinks& out);

}  // namespace ats::station

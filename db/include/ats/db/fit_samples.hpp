// fit_samples.hpp — what `ats fit` reads from the store: per (run, device) the
// samples in physical units, and which runs / devices there are to fit.
//
// Conversion of a stored sample (samples row + run_devices.load_ohm):
//   output (mA) = raw_value / load_ohm · 1000   raw_unit "V"  (station runs: volts across the load)
//               = raw_value / load_ohm          raw_unit "mV"
//               = raw_value                     raw_unit "mA" (imported runs)
//               = raw_value · 1000              raw_unit "A"
//               = raw_value / 1000              raw_unit "uA"
//   a_i, a_p, a_o = samples.input_g, pendulous_g, output_axis_g when not NULL,
//                   else a_i = cos θ, a_p = sin θ, a_o = 0 with θ = position_deg (DOMAIN.md)
//   case temperature = fixture_temp_c, else dut_temp_c (then the device sensor is the
//                      only temperature), else the sample is skipped (counted)
//
// Reads go by primary-key range (run_id, seq) of one run; reading every device
// of a run in ONE scan (read_run_fit_samples) avoids scanning the run once per device.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/records.hpp"

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace ats::db {

/// One reading in physical units (see the file comment for the conversion).
struct FitSampleRow {
  double time_s = 0.0;        ///< since run start, s
  double output = 0.0;        ///< output in DeviceRunSamples::output_unit (mA)
  double input_g = 0.0;       ///< a_i, g
  double pendulous_g = 0.0;   ///< a_p, g
  double output_axis_g = 0.0; ///< a_o, g
  std::optional<double> dut_temp_c;  ///< device internal sensor, °C, when read
  double case_temp_c = 0.0;   ///< fixture / case, °C (dut_temp_c when the fixture was not measured)
  std::int32_t cycle = 0;     ///< 0-based thermal cycle
  std::int32_t segment = 0;   ///< 0-based plan segment
};

/// All samples of one device in one run, ordered by seq.
struct DeviceRunSamples {
  RowId run_id = 0;
  RowId device_id = 0;
  std::string output_unit = "mA";
  std::vector<FitSampleRow> samples;
  std::int64_t skipped_no_temperature = 0;  ///< rows with neither fixture nor DUT temperature
};

/// Samples of `device_id` in `run_id`. Fails with not_found when the device is
/// not registered in the run (run_devices), invalid_argument naming run, device,
/// seq and field when a V/mV reading has no (or a non-positive) load_ohm, or
/// the raw_unit is not one of V, mV, A, mA, uA. A registered device without
/// samples gives an empty vector.
[[nodiscard]] Result<DeviceRunSamples> read_device_fit_samples(Database& db, RowId run_id, RowId device_id);

/// Samples of every device of `run_id`, in one scan of the run, keyed by device id.
/// Every device registered in the run has an entry (possibly empty). Fails like
/// read_device_fit_samples; not_found when the run does not exist.
[[nodiscard]] Result<std::map<RowId, DeviceRunSamples>> read_run_fit_samples(Database& db, RowId run_id);

/// A run a device took part in, as the fit needs to know it.
struct FitRunInfo {
  RowId run_id = 0;
  std::string guid;
  RunStatus status = RunStatus::running;
  std::string source;          ///< "station" or "import"
  std::string started_at_utc;
  std::int64_t sample_count = 0;  ///< samples of this device in the run
};

/// Runs of a device (through run_devices), oldest first (started_at, id), with
/// the device's sample count in each. Empty when the device took part in none.
[[nodiscard]] Result<std::vector<FitRunInfo>> fit_runs_of_device(Database& db, RowId device_id);

/// A device of a run, as the fit needs to know it.
struct FitDeviceInfo {
  RowId device_id = 0;
  std::string serial;
  std::string model;
  std::optional<double> load_ohm;
};

/// Devices of a run (run_devices joined with devices), by slot then device id.
/// Empty when the run has no devices or does not exist.
[[nodiscard]] Result<std::vector<FitDeviceInfo>> fit_devices_of_run(Database& db, RowId run_id);

/// Source of a run ("station" / "import"); not_found if the run does not exist.
[[nodiscard]] Result<std::string> run_source(Database& db, RowId run_id);

}  // namespace ats::db

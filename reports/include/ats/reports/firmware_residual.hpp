// firmware_residual.hpp — what firmware will really deliver: the residual of exactly what an
// exported coefficient set compensates, evaluated by the C99 reference itself.
//
//     residual_i = (a_i,firmware − a_i) · 1e6                                            µg
//     a_i,firmware = ats_coeff_compensate_step(parse(encode_blob(set)), state_run, t_i,
//                                              output_i, T_read,i)           (ats_coeff.h)
//
// The set is encoded into its blob and parsed by reports/firmware/ats_coeff.c, and every
// reading goes through ats_coeff_compensate_step(): the bytes and the arithmetic a unit runs,
// not a model of them. Each run starts from a fresh state (the unit powered on at the run's
// first reading), readings in time order. T_read is the temperature the unit itself reads:
// its own sensor when the fit used it ("device_sensor"), else the case temperature — which a
// format-1 set uses as it is and a format-2 set passes through the lag τ. Readings whose
// model temperature falls outside the calibrated range are compensated at the clipped
// temperature, as firmware does, and counted in n_clipped.
//
// Figures (µg): rms and max |r| over all readings; per model-temperature bin of
// bin_width_c (edges at multiples of the width, as the fit's residual bins); and the noise
// sqrt(Σ(r_k − r_{k−1})² / (2·M)) over the M pairs of successive readings of one run at the
// same a_i (differences remove what varies slowly: what is left is the reading noise).
#pragma once

#include "ats/fit/fit_types.hpp"
#include "ats/reports/coefficient_set.hpp"
#include "ats/reports/error.hpp"
#include "ats/reports/run_report_model.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace ats::reports {

/// One reading as a unit would see it, with the truth it is judged against.
struct FirmwareReading {
  int run_index = 0;          ///< which run (a fresh firmware state per run)
  double time_s = 0.0;        ///< s, non-decreasing within a run
  double output = 0.0;        ///< raw output in the set's output unit (e.g. mA)
  double input_g = 0.0;       ///< the true a_i, g
  double read_temp_c = 0.0;   ///< the temperature the unit reads (its sensor, else the case), °C
  double model_temp_c = 0.0;  ///< the fit's model temperature, °C (chooses the bin only)
};

struct FirmwareResidual {
  std::uint16_t format_version = kFormatV1;  ///< of the set evaluated
  std::vector<std::string> terms;            ///< compensated_terms(set), e.g. {"K0", "K1", "h"}
  std::size_t n = 0;                         ///< readings evaluated
  std::size_t n_clipped = 0;                 ///< of which outside the calibrated range (clipped)
  double rms_ug = 0.0, max_abs_ug = 0.0;
  double noise_ug = 0.0;                     ///< see the file comment; 0 with no pair
  std::vector<fit::ResidualBin> bins;        ///< by model temperature, bins with n = 0 left out
};

/// The firmware residual of `set` over `readings` (any order: sorted by run, then time).
/// Fails with the encoder's error for an invalid set, bad_value when the readings are empty
/// or bin_width_c ≤ 0, or the C reference's status (bad_input, time_not_increasing,
/// scale_not_positive) naming the reading.
[[nodiscard]] CoeffResult<FirmwareResidual> firmware_residual(const CoefficientSet& set,
                                                              std::span<const FirmwareReading> readings,
                                                              double bin_width_c);

/// The readings of one run of a fit for firmware_residual(): T_read is the device sensor when
/// fit.temperature_source is "device_sensor", else the case temperature; the model
/// temperature is model_temperatures(fit, inputs). Inputs without the needed temperature are
/// left out. `inputs` in time order.
std::vector<FirmwareReading> firmware_readings(const fit::FitResult& fit, int run_index,
                                               const std::vector<ModelInput>& inputs);

/// {"format_version", "terms", "n", "n_clipped", "rms_ug", "max_abs_ug", "noise_ug",
///  "bins": [{temp_lo_c, temp_hi_c, n, rms_ug, max_abs_ug}]} (docs/fit-json.md).
nlohmann::json to_json(const FirmwareResidual& r);

}  // namespace ats::reports

// plan_check.hpp — `ats plan check`: predict, before the chamber moves, how well a plan
// will determine every fit coefficient and the compensation residual (covariance
// analysis, fit/plan_covariance.hpp), and whether that is good enough for the plan's
// limit. User documentation: docs/plan-check.md.
//
// Timeline: the plan's profile is run once, in fast simulated time, by the same parts the
// virtual rig and the run engine use: thermal::ChamberModel (chamber file, default
// fixtures/rig/chamber.toml, with the plan's device count) behind an InProcessChamber,
// driven by thermal::ProfileRunner with runner_config_for(plan) on a SteppedClock, one
// control period per sampling interval, from the chamber's initial state through
// preconditioning and every segment. At every sample time t_k = k·interval_s the case
// temperature of the devices (the model's mean device temperature) and the fixture
// temperature (the model's product probe) are recorded. The cascade is fed what the
// engine feeds it: the fixture probe when the plan has scanner.fixture_channel, else the
// mean device temperature.
//
// Predicted readings of a device, per sample and per position θ it is read at:
// a_i = cos θ, a_p = sin θ, a_o = 0, time t_k (all positions of one sample share t_k, as
// the engine stores them). With a temp_channel the fit uses the device sensor: T = the
// element temperature, case temperature lagged by the device model's τ (lag.hpp, the
// simulator's own discretisation), plus the sensor offset. Without one the fit sees the
// fixture channel as case temperature and fits a lag: the nominal τ is then the sum of
// the fixture→case and case→element time constants (chamber file + device model), the
// first moment of the two-stage lag.
//
// Devices that share (model, positions, temperature source) share one prediction: the
// representative's nominal coefficients come from the device-model file entry the rig
// wires it to (plan device i → entry i mod N). 16 devices of one model cost one
// covariance computation; the timeline is simulated once per plan.
#pragma once

#include "ats/fit/fit_types.hpp"
#include "ats/fit/plan_covariance.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/error.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ats::station {

struct PlanCheckOptions {
  std::filesystem::path chamber_file;       ///< empty: <repo>/fixtures/rig/chamber.toml
  std::filesystem::path device_model_file;  ///< empty: <repo>/fixtures/rig/devices.toml
  std::optional<double> noise_ug;           ///< overrides plan [check] and the device model, µg rms
  std::optional<double> temp_noise_c;       ///< overrides plan [check] and the device model, °C rms
  std::optional<int> bias_order, sf_order;  ///< override the plan's [fit] maxima
};

/// The plan's thermal history as the simulator predicts it, one entry per sample.
struct PlanTrajectory {
  std::vector<double> time_s;          ///< t_k = k·interval_s, s
  std::vector<double> case_temp_c;     ///< device case temperature (mean of the model's devices), °C
  std::vector<double> fixture_temp_c;  ///< fixture probe, °C
  double duration_s = 0.0;             ///< until the profile completed, s
  double fixture_to_case_tau_s = 0.0;  ///< chamber model's device time constant C_d/G_d, s
  bool completed = false;              ///< false: stopped or hit the time cap
};

/// Run the plan's profile on the chamber model in simulated time (see above). Fails
/// (fatal) when the profile does not build (limits), or the run does not complete within
/// 2 × nominal total + 6 h of simulated time.
[[nodiscard]] thermal::Result<PlanTrajectory> simulate_plan_trajectory(const Plan& plan, const thermal::ChamberParams& chamber);

/// The FitOptions `ats plan check` analyses for a plan: t_ref, fixed orders = the plan's
/// [fit] maxima (or the overrides), lag auto when [fit] use_lag (only used without a
/// device sensor), hysteresis from use_hysteresis, K2/δ on.
fit::FitOptions plan_check_fit_options(const Plan& plan, const PlanCheckOptions& options = {});

/// Nominal coefficients of a simulated device at its own T_ref; `extra_tau_s` is added
/// to its τ (the fixture→case lag when the fit sees the fixture temperature).
fit::NominalCoefficients nominal_of(const SimAccelerometerParams& device, double extra_tau_s = 0.0);

/// Predicted readings of plan device `device_index` (noise-free; `output` left 0).
/// Fails (fatal) when the device has no temperature reading at all (no temp_channel and
/// no scanner.fixture_channel).
[[nodiscard]] thermal::Result<std::vector<fit::FitSample>> predicted_samples(const Plan& plan, const PlanTrajectory& trajectory,
                                                                             std::size_t device_index,
                                                                             const SimAccelerometerParams& device_model);

/// One prediction shared by devices of the same model, positions and temperature source.
struct DeviceGroupCheck {
  std::string model;                 ///< plan's device model
  std::vector<std::string> serials;  ///< plan devices in this group
  std::string representative;        ///< device-model entry used (its serial in the model file)
  std::vector<double> positions_deg;
  bool device_sensor = false;
  fit::PlanNoise noise;
  std::string noise_source;          ///< "command line", "plan [check]" or "device model"
  fit::PlanCovariance covariance;
};

struct PlanCheckReport {
  std::string plan_path;
  double duration_s = 0.0;           ///< simulated run time, s
  double interval_s = 0.0;
  int n_devices = 0;
  fit::FitOptions fit_options;
  std::optional<double> residual_limit_ug;  ///< plan [check] residual_limit_ug
  std::vector<DeviceGroupCheck> groups;
  double residual_max_ug = 0.0;       ///< worst group
  double residual_rms_ug = 0.0;       ///< worst group
  bool compensation_determined = true;  ///< every group
  bool good_enough = true;            ///< determined and (no limit or max ≤ limit)
  std::string verdict;                ///< one line
};

/// Everything `ats plan check` prints. Fails (fatal, one line naming the file and field)
/// when the chamber or device-model file cannot be read, the trajectory fails, a device
/// has no temperature reading or the covariance analysis refuses its input.
[[nodiscard]] thermal::Result<PlanCheckReport> check_plan_covariance(const Plan& plan, const PlanCheckOptions& options = {});

}  // namespace ats::station

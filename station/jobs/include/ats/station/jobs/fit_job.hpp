// fit_job.hpp — `ats fit`: read runs from the store, fit each device, store the fits.
//
// For each device to fit (every device of `run_id`, which must be completed or imported,
// or the one device `device_serial` over all its completed or imported runs with samples;
// other runs only with allow_incomplete — lineage rules in fit_lineage.hpp), the job
//   0. returns the stored fit when the same runs were fitted with the same options before
//      (fits.request_key), instead of storing a duplicate;
//   1. reads its samples (db/fit_samples.hpp: output in mA, a_i/a_p/a_o, temperatures)
//      into one fit::FitDataset, run_index = position of the run in the list (0, 1, …);
//   2. fits the model (fit::fit_thermal_model) with FitOptions from the request: the
//      named model (fit_model_names()), T_ref and maximum orders from the request, else
//      from the [fit] section of the first run's plan snapshot, else the fit library's;
//   3. fits each run alone with the chosen orders (the pooled fit IS the per-run fit when
//      there is one run) for the per-run parameters, and computes in-run stability:
//      Allan bias instability on the longest soak (|dT/dt| ≤ the soak deadband over the
//      rate window) of at least kMinSoakPoints sample times, of the compensation
//      residual e(t) = mean over the readings at t of output/K1(T) − K0(T) − a_i;
//   4. across runs (≥ 2 runs): run-to-run repeatability, drift per run and per day, and
//      whether thermal training has settled (fit/stability.hpp) for bias and SF at T_ref;
//   5. what firmware will deliver: the coefficient set `ats export` would build from the
//      fit, its firmware residual over the fit's runs through the C99 reference, for blob
//      format 1 and (when the fit found τ, h or c) format 2 (reports/firmware_residual.hpp);
//      and, when the plan snapshot has [acceptance], the acceptance checks on it (verdict.hpp);
//   6. stores, in one transaction per device: ONE fits row (model name, result_json =
//      fit::to_json of the pooled FitResult plus the fields of docs/fit-json.md
//      "Stored by ats fit", device_id, software version, request key, incomplete mark,
//      fit_runs = the runs used) and, for a complete fit, run_parameters per run (names
//      below; only estimated terms, never undetermined ones); then the device's
//      run_parameters follow its current fit (fit_lineage.hpp).
//
// run_parameters names (units): bias_tref_g (g), sf_tref (mA/g), bias_b<k>_g_per_c[<k>]
// (g/°C^k), sf_s<k>_per_c[<k>] (1/°C^k), tau_s (s), hysteresis_g (g), residual_rms_ug (µg),
// bias_instability_ug (µg); sigma = 1σ in the same unit (NULL when not available). A fit
// owns these names of its (run, device) pairs: they are replaced as a set.
#pragma once

#include "ats/db/database.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/records.hpp"
#include "ats/fit/fit_types.hpp"
#include "ats/station/run/verdict.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

/// Which terms a fit includes (each on top of the previous):
///   bias              — K0(T) polynomial, K1 constant (s_k off), no lag, no hysteresis
///   bias_sf           — K0(T) and K1(T) polynomials (T = device sensor, else case, no lag)
///   bias_sf_lag       — + first-order lag τ of the element behind the case (no sensor)
///   bias_sf_lag_hyst  — + hysteresis branch offset h (default)
enum class FitModel { bias, bias_sf, bias_sf_lag, bias_sf_lag_hyst };
std::string_view to_string(FitModel m);
std::optional<FitModel> parse_fit_model(std::string_view name);
/// "bias, bias_sf, bias_sf_lag, bias_sf_lag_hyst" (for help and messages).
std::string fit_model_names();

enum class OrderSelect { bic, cv };

struct FitJobRequest {
  std::optional<db::RowId> run_id;         ///< fit every device of this run, or
  std::optional<std::string> device_serial;  ///< this device over all its runs
  std::optional<FitModel> model;           ///< empty: from the plan's use_lag/use_hysteresis, else bias_sf_lag_hyst
  std::optional<int> bias_order;           ///< fixes n (with sf_order, or alone for model bias)
  std::optional<int> sf_order;             ///< fixes m
  OrderSelect order_select = OrderSelect::bic;
  std::optional<double> t_ref_c;           ///< empty: plan [fit] t_ref_c, else 25 °C
  std::optional<double> nominal_k1_per_g;  ///< K1 for one-orientation devices, mA/g (see nominal_k1_source)
  std::optional<double> temp_noise_c;      ///< temperature-reading noise, °C rms; empty: plan [fit] temp_noise_c, else kDefaultTempNoiseC
  std::string software_version;            ///< empty: this build's
  bool allow_incomplete = false;           ///< also fit runs neither completed nor imported (fit marked)
};

/// Where a one-orientation device's K1 came from.
///   "option" (--nominal-k1), "previous_fit" (the device's latest stored fit with K1_ref
///   estimated), "default" (kDefaultNominalK1MaPerG).
inline constexpr double kDefaultNominalK1MaPerG = 1.3;  ///< DOMAIN.md illustrative 1.2–1.5 mA/g
/// Temperature-reading noise a fit assumes without --temp-noise-c and without a plan snapshot
/// (imported runs), °C rms: the station's sensors as plan [check] and [fit] assume them.
inline constexpr double kDefaultTempNoiseC = 0.01;
/// A soak needs this many sample times for its Allan deviation (cluster sizes 1…16).
inline constexpr int kMinSoakPoints = 32;

/// Result for one device.
struct DeviceFit {
  db::RowId device_id = 0;
  std::string serial;
  bool ok = false;
  std::string error;                 ///< one line when !ok (nothing was stored for this device)
  std::vector<db::RowId> run_ids;    ///< runs used, in run_index order
  std::vector<std::string> skipped;  ///< runs not used and why (device mode)
  fit::FitResult result;             ///< pooled fit
  std::optional<db::RowId> fit_id;   ///< fits.id when stored (or found stored)
  nlohmann::json json;               ///< the stored result_json (+ "fit_id")
  std::vector<db::RunParameter> run_parameters;  ///< as stored (empty when reused)
  bool reused = false;               ///< the same runs and options were fitted before: that fit
  std::string created_at_utc;        ///< when the reused fit was made (fits.created_at)
  bool incomplete = false;           ///< fitted from a run neither completed nor imported
  std::vector<VerdictCheck> acceptance;  ///< [acceptance] checks on the fit (plan has none: empty)
  std::optional<db::CurrentFit> current;  ///< the device's current fit after this job
};

enum class FitJobFailure { none, bad_input, runtime };

struct FitJobResult {
  FitJobFailure failure = FitJobFailure::none;  ///< job-level failure (nothing fitted)
  std::string message;                          ///< one line when failure != none
  std::vector<DeviceFit> devices;
  bool all_ok() const;  ///< no job failure and every device fitted
};

/// Run the job on an open store (see the file comment). Job-level failures:
/// bad_input — neither or both of run_id/device_serial, unknown run or device (named),
///             a run neither completed nor imported (without allow_incomplete: the reason
///             names its status), a run with no samples, a device with no usable runs, orders outside 0..5,
///             --order-select cv with fewer than 3 runs, fixed orders given only partly;
/// runtime   — a store read/write failed.
/// A device whose own fit fails (e.g. no samples in that run) is reported in
/// DeviceFit::error and the others are still fitted and stored.
FitJobResult run_fit_job(db::Database& db, const FitJobRequest& request);

/// run_parameters name of b_k / s_k: bias_b1_g_per_c, bias_b2_g_per_c2, sf_s1_per_c, sf_s3_per_c3.
std::string bias_parameter_name(int k);
std::string sf_parameter_name(int k);

}  // namespace ats::station

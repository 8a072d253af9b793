// firmware_residual.cpp — the residual a unit delivers, through the C99 reference
// (firmware_residual.hpp).
#include "ats/reports/firmware_residual.hpp"

#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_from_fit.hpp"
#include "ats_coeff.h"
#include "ats/fit/units.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace ats::reports {
namespace {
using fit::kUgPerG;

// Two a_i closer than this are the same position, g (as the station's verdict groups them).
constexpr double kSameAxisG = 1e-6;

CoeffErrorCode code_of(ats_coeff_status st) {
  switch (st) {
    case ATS_COEFF_ERR_BAD_INPUT: return CoeffErrorCode::bad_input;
    case ATS_COEFF_ERR_SCALE_NOT_POSITIVE: return CoeffErrorCode::scale_not_positive;
    case ATS_COEFF_ERR_TIME_NOT_INCREASING: return CoeffErrorCode::time_not_increasing;
    default: return CoeffErrorCode::bad_value;
  }
}

}  // namespace

CoeffResult<FirmwareResidual> firmware_residual(const CoefficientSet& set, std::span<const FirmwareReading> readings,
                                                double bin_width_c) {
  if (readings.empty()) return std::unexpected(CoeffError{CoeffErrorCode::bad_value, "firmware residual: no readings"});
  if (!(bin_width_c > 0.0))
    return std::unexpected(CoeffError{CoeffErrorCode::bad_value, "firmware residual: bin width must be > 0 degC"});
  const auto blob = encode_blob(set);
  if (!blob) return std::unexpected(blob.error());
  ats_coeff_set unit;
  if (const ats_coeff_status st = ats_coeff_parse(blob.value().data(), blob.value().size(), nullptr, &unit);
      st != ATS_COEFF_OK)
    return std::unexpected(CoeffError{code_of(st), std::string("firmware residual: the C reference refused the blob: ") +
                                                       ats_coeff_status_name(st)});

  std::vector<std::size_t> order(readings.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto& x = readings[a];
    const auto& y = readings[b];
    return x.run_index != y.run_index ? x.run_index < y.run_index : x.time_s < y.time_s;
  });

  FirmwareResidual out;
  out.format_version = set.format_version;
  out.terms = compensated_terms(set);
  const double w = bin_width_c;
  const double lo0 = std::floor(set.cal_min_c / w) * w;
  const int nbins = std::max(1, static_cast<int>(std::floor((set.cal_max_c - lo0) / w)) + 1);
  std::vector<double> bin_ss(nbins, 0.0), bin_max(nbins, 0.0);
  std::vector<int> bin_n(nbins, 0);
  double ss = 0.0, diff_ss = 0.0;
  std::size_t diff_n = 0;
  std::map<long long, double> last_by_axis;  // within the current run
  ats_comp_state state;
  int run = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const FirmwareReading& r = readings[order[k]];
    if (k == 0 || r.run_index != run) {  // power-on at the run's first reading
      ats_comp_state_init(&state);
      last_by_axis.clear();
      run = r.run_index;
    }
    ats_comp_result c;
    const ats_coeff_status st = ats_coeff_compensate_step(&unit, &state, r.time_s, r.output, r.read_temp_c, &c);
    if (st != ATS_COEFF_OK)
      return std::unexpected(CoeffError{code_of(st), "firmware residual: run index " + std::to_string(r.run_index) +
                                                         ", reading at " + std::to_string(r.time_s) +
                                                         " s: " + ats_coeff_status_name(st) + " (" +
                                                         ats_coeff_strerror(st) + ")"});
    const double e_ug = (c.accel_g - r.input_g) * kUgPerG;
    ss += e_ug * e_ug;
    out.max_abs_ug = std::max(out.max_abs_ug, std::abs(e_ug));
    out.n_clipped += (c.flags & (ATS_COMP_FLAG_TEMP_BELOW_RANGE | ATS_COMP_FLAG_TEMP_ABOVE_RANGE)) != 0;
    const int b = std::clamp(static_cast<int>(std::floor((r.model_temp_c - lo0) / w)), 0, nbins - 1);
    bin_ss[b] += e_ug * e_ug;
    bin_max[b] = std::max(bin_max[b], std::abs(e_ug));
    ++bin_n[b];
    const auto axis = static_cast<long long>(std::llround(r.input_g / kSameAxisG));
    if (const auto it = last_by_axis.find(axis); it != last_by_axis.end()) {
      diff_ss += (e_ug - it->second) * (e_ug - it->second);
      ++diff_n;
    }
    last_by_axis[axis] = e_ug;
  }
  out.n = order.size();
  out.rms_ug = std::sqrt(ss / static_cast<double>(out.n));
  out.noise_ug = diff_n > 0 ? std::sqrt(diff_ss / (2.0 * static_cast<double>(diff_n))) : 0.0;
  for (int b = 0; b < nbins; ++b)
    if (bin_n[b] > 0)
      out.bins.push_back({lo0 + b * w, lo0 + (b + 1) * w, bin_n[b], std::sqrt(bin_ss[b] / bin_n[b]), bin_max[b]});
  return out;
}

std::vector<FirmwareReading> firmware_readings(const fit::FitResult& fit, int run_index,
                                               const std::vector<ModelInput>& inputs) {
  const std::vector<double> model_c = model_temperatures(fit, inputs);
  const bool sensor = fit.temperature_source == "device_sensor";
  std::vector<FirmwareReading> out;
  out.reserve(inputs.size());
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::optional<double> read = sensor ? inputs[i].device_temp_c : inputs[i].case_temp_c;
    if (!read || !std::isfinite(model_c[i])) continue;
    out.push_back({run_index, inputs[i].time_s, inputs[i].output, inputs[i].input_g, *read, model_c[i]});
  }
  return out;
}

nlohmann::json to_json(const FirmwareResidual& r) {
  nlohmann::json bins = nlohmann::json::array();
  for (const auto& b : r.bins)
    bins.push_back({{"temp_lo_c", b.temp_lo_c}, {"temp_hi_c", b.temp_hi_c}, {"n", b.n}, {"rms_ug", b.rms_ug},
                    {"max_abs_ug", b.max_abs_ug}});
  return {{"format_version", r.format_version}, {"terms", r.terms}, {"n", r.n}, {"n_clipped", r.n_clipped},
          {"rms_ug", r.rms_ug}, {"max_abs_ug", r.max_abs_ug}, {"noise_ug", r.noise_ug}, {"bins", bins}};
}

}  // namespace ats::reports

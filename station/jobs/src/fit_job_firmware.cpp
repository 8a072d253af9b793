// fit_job_firmware.cpp — a fit's firmware residual and acceptance inputs (fit_job_firmware.hpp).
#include "fit_job_firmware.hpp"

#include "ats/reports/coeff_from_fit.hpp"
#include "ats/reports/firmware_residual.hpp"

namespace ats::station::detail {
namespace {

/// Input-referred readings of one run as the report and the fit see them.
std::vector<reports::ModelInput> inputs_of(const db::DeviceRunSamples& run) {
  std::vector<reports::ModelInput> out;
  out.reserve(run.samples.size());
  for (const auto& r : run.samples)
    out.push_back({r.time_s, r.output, r.input_g, r.pendulous_g, r.output_axis_g, r.dut_temp_c, r.case_temp_c});
  return out;
}

std::optional<double> estimated(const fit::Coefficient& c) {
  return c.status == fit::TermStatus::estimated ? c.value : std::nullopt;
}

std::string terms_text(const reports::FirmwareResidual& r) {
  std::string s = "blob format " + std::to_string(r.format_version) + ":";
  for (std::size_t i = 0; i < r.terms.size(); ++i) s += (i ? ", " : " ") + r.terms[i];
  return s;
}

}  // namespace

FirmwareFigures firmware_figures(const fit::FitResult& fit, const nlohmann::json& doc,
                                 const std::vector<const db::DeviceRunSamples*>& runs, double bin_width_c) {
  FirmwareFigures out;
  AcceptanceInputs& a = out.acceptance;
  if (!fit.bias.empty()) a.bias_g = estimated(fit.bias[0]);
  if (fit.bias.size() > 1) a.bias_tc_g_per_c = estimated(fit.bias[1]);
  if (!fit.sf.empty()) a.sf_tc_per_c = estimated(fit.sf[0]);

  auto unavailable = [&](const std::string& why) {
    a.unavailable = why;
    out.json = {{"available", false}, {"reason", why}};
    return out;
  };
  reports::FitProvenance p;
  p.device_serial = fit.device_serial;
  const auto set = reports::coefficient_set_from_fit_json(doc, p);
  if (!set) {
    // The message starts with "fit 0 (SN): "; the fit has no id yet.
    const std::string prefix = "fit 0 (" + fit.device_serial + "): ";
    const std::string& m = set.error().message;
    return unavailable(m.rfind(prefix, 0) == 0 ? m.substr(prefix.size()) : m);
  }
  std::vector<reports::FirmwareReading> readings;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const auto run = reports::firmware_readings(fit, static_cast<int>(r), inputs_of(*runs[r]));
    readings.insert(readings.end(), run.begin(), run.end());
  }
  const auto v1 = reports::firmware_residual(reports::as_format_1(set.value()), readings, bin_width_c);
  if (!v1) return unavailable(v1.error().message);
  out.json = {{"available", true},
              {"method", "each reading of the fit's runs compensated by the C99 reference "
                         "(ats_coeff_compensate_step, one power-on per run) from the exported blob"},
              {"v1", reports::to_json(v1.value())}};
  reports::FirmwareResidual judged = v1.value();
  if (set.value().format_version == reports::kFormatV2) {
    const auto v2 = reports::firmware_residual(set.value(), readings, bin_width_c);
    if (!v2) return unavailable(v2.error().message);
    out.json["v2"] = reports::to_json(v2.value());
    judged = v2.value();
  }
  // The top level is the format `ats export` writes by default: what acceptance judges.
  out.json.update(reports::to_json(judged));
  a.firmware_residual_ug = judged.rms_ug;
  a.noise_ug = judged.noise_ug;
  a.firmware_what = terms_text(judged);
  return out;
}

}  // namespace ats::station::detail

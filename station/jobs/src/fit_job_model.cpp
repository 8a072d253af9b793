// fit_job_model.cpp — model names and run_parameters names of the fit job (fit_job.hpp).
#include "ats/station/jobs/fit_job.hpp"

#include "ats/input/enum_names.hpp"

namespace ats::station {

namespace {
constexpr input::EnumNames<FitModel, 4> kModels{{
    {FitModel::bias, "bias"},
    {FitModel::bias_sf, "bias_sf"},
    {FitModel::bias_sf_lag, "bias_sf_lag"},
    {FitModel::bias_sf_lag_hyst, "bias_sf_lag_hyst"},
}};

// "_per_c" for k = 1, "_per_c2" … for higher powers.
std::string per_c(int k) { return "_per_c" + (k > 1 ? std::to_string(k) : std::string()); }
}  // namespace

std::string_view to_string(FitModel m) { return input::name_of(kModels, m, "?"); }

std::optional<FitModel> parse_fit_model(std::string_view name) { return input::value_named(kModels, name); }

std::string fit_model_names() {
  std::string out;
  for (const auto& [model, name] : kModels) out += (out.empty() ? "" : ", ") + std::string(name);
  return out;
}

std::string bias_parameter_name(int k) { return "bias_b" + std::to_string(k) + "_g" + per_c(k); }
std::string sf_parameter_name(int k) { return "sf_s" + std::to_string(k) + per_c(k); }

}  // namespace ats::station

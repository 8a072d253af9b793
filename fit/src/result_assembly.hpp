// result_assembly.hpp — internal: FitResult from the final solve (units, σ, residuals, outliers).
#pragma once

#include <array>
#include <string>

#include "ats/fit/dataset.hpp"
#include "ats/fit/fit_types.hpp"
#include "prepared.hpp"
#include "solve.hpp"
#include "temp_noise.hpp"

namespace ats::fit::detail {

struct AssemblyInput {
  const FitDataset& data;
  const FitOptions& opt;
  const Prepared& p;  ///< temp_c at the final τ
  const DataChecks& checks;
  const SolveOutcome& solve;
  const CoefficientCovariance& covariance;  ///< σ of the coefficients (temp_noise.hpp)
  const std::array<TermStatus, kNumParams>& status;
  const std::array<std::string, kNumParams>& why;
  double tau_s;
};

/// Fill the coefficient, residual and outlier fields of `out` (order fields are set by the caller).
void assemble_result(const AssemblyInput& in, FitResult& out);

}  // namespace ats::fit::detail

// allan.hpp — in-run stability: overlapping Allan deviation (IEEE Std 952).
//
// For equally spaced values y_k (interval τ0) and cluster size m (τ = m·τ0),
// cumulative sums x_j = τ0·Σ_{k<j} y_k, and
//   σ²(τ) = Σ_{j=0}^{N−2m} (x_{j+2m} − 2x_{j+m} + x_j)² / (2τ²(N − 2m + 1)).
// Cluster sizes m = 1, 2, 4, … while 2m < N (octave spacing).
// Bias instability (IEEE 952 convention) = min σ(τ) / 0.664 over the computed τ.
#pragma once

#include <cstddef>
#include <vector>

namespace ats::fit {

struct AllanDeviation {
  std::vector<double> tau_s;  ///< averaging times, s
  std::vector<double> adev;   ///< σ(τ), in the unit of the input values
};

/// Overlapping ADEV of equally spaced values (unit preserved, e.g. g).
/// Fewer than 3 values or interval_s ≤ 0 gives empty vectors.
AllanDeviation allan_deviation(const std::vector<double>& values, double interval_s);

struct BiasInstability {
  bool valid = false;      ///< false when the ADEV was empty
  double value = 0.0;      ///< min ADEV / 0.664, unit of the values
  double tau_at_min_s = 0.0;
  double min_adev = 0.0;
};

BiasInstability bias_instability(const AllanDeviation& adev);

/// A soak segment: [begin, end) indices of samples where |dT/dt| stays ≤ max_rate_c_per_min
/// for at least min_duration_s. time_s ascending, equal sizes (else empty result).
struct IndexRange {
  std::size_t begin = 0, end = 0;
};
std::vector<IndexRange> soak_segments(const std::vector<double>& time_s,
                                      const std::vector<double>& temp_c,
                                      double max_rate_c_per_min, double min_duration_s);

}  // namespace ats::fit

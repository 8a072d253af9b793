#include "ats/thermal/soak.hpp"

#include <cmath>
#include <stdexcept>

namespace ats::thermal {

SoakDetector::SoakDetector(double stable_rate_c_per_min, double stable_for_s, double rate_window_s)
    : stable_rate_c_per_min_(stable_rate_c_per_min), stable_for_s_(stable_for_s), rate_(rate_window_s) {
  if (!(stable_rate_c_per_min > 0.0)) throw std::invalid_argument("SoakDetector: stable_rate_c_per_min must be > 0");
  if (!(stable_for_s >= 0.0)) throw std::invalid_argument("SoakDetector: stable_for_s must be >= 0");
}

bool SoakDetector::update(double t_s, double device_temp_c) {
  if (!std::isfinite(t_s) || !std::isfinite(device_temp_c)) {
    reset();
    return false;
  }
  rate_.add(t_s, device_temp_c);
  rate_c_per_min_ = rate_.rate_c_per_min();
  if (rate_c_per_min_ && std::abs(*rate_c_per_min_) < stable_rate_c_per_min_) {
    if (!below_since_s_) below_since_s_ = t_s;
    stable_ = t_s - *below_since_s_ >= stable_for_s_;
  } else {
    below_since_s_.reset();
    stable_ = false;
  }
  return stable_;
}

double SoakDetector::below_for_s(double t_s) const { return below_since_s_ ? t_s - *below_since_s_ : 0.0; }

void SoakDetector::reset() {
  rate_.clear();
  rate_c_per_min_.reset();
  below_since_s_.reset();
  stable_ = false;
}

}  // namespace ats::thermal

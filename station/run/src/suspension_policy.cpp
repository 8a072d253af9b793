// suspension_policy.cpp — too many / too long suspensions (suspension_policy.hpp).
#include "ats/station/run/suspension_policy.hpp"

#include <cstdio>

namespace ats::station {

std::optional<std::string> SuspensionPolicy::on_suspended(double t_s) {
  since_s_ = t_s;
  ++total_;
  begun_s_.push_back(t_s);
  while (!begun_s_.empty() && t_s - begun_s_.front() >= kWindow_s) begun_s_.pop_front();
  if (static_cast<long>(begun_s_.size()) <= limits_.max_suspensions_per_hour) return std::nullopt;
  char b[200];
  std::snprintf(b, sizeof b, "%zu suspensions within %.0f s (recovery.max_suspensions_per_hour = %d): the run does not settle",
                begun_s_.size(), t_s - begun_s_.front(), limits_.max_suspensions_per_hour);
  return std::string(b);
}

void SuspensionPolicy::on_cleared(double) { since_s_.reset(); }

std::optional<std::string> SuspensionPolicy::check(double t_s) const {
  if (!since_s_ || t_s - *since_s_ <= limits_.recover_within_s) return std::nullopt;
  char b[160];
  std::snprintf(b, sizeof b, "not recovered within %.0f s (recovery.recover_within_s; suspended since %.1f s)",
                limits_.recover_within_s, *since_s_);
  return std::string(b);
}

}  // namespace ats::station

// plan_recovery.cpp — [recovery]: how a run heals and when it gives up
// (RecoveryConfig in plan.hpp, docs/plan.md).
#include "ats/station/plan/plan_sections.hpp"

#include <cstdio>

namespace ats::station::detail {

bool read_recovery(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  RecoveryConfig& c = plan.recovery;
  c.recover_within_s = plan.safe_state.safe_hold_s;  // default: the chamber's safe hold
  const toml::table* t = root.sub_table("recovery", false);
  if (!t) return true;
  TableReader r(*t, "recovery", sink);
  c.clear_for_s = r.number_or("clear_for_s", 60.0, in_range("a duration in s", 0.0, 86400.0));
  c.max_suspensions_per_hour =
      r.integer_or("max_suspensions_per_hour", 5, int_in_range("a number of suspensions", 1, 1000));
  c.recover_within_s = r.number_or("recover_within_s", c.recover_within_s, positive("a duration in s"));
  c.reconnect_min_s = r.number_or("reconnect_min_s", 2.0, in_range("a duration in s", 0.01, 3600.0));
  c.reconnect_max_s = r.number_or("reconnect_max_s", 60.0, in_range("a duration in s", 0.01, 3600.0));
  c.channel_retries = r.integer_or("channel_retries", 1, int_in_range("a number of retries", 0, 5));
  if (sink.count() == before && c.reconnect_max_s < c.reconnect_min_s) {
    char b[160];
    std::snprintf(b, sizeof b, "expected a duration in s >= reconnect_min_s (%g), got %g", c.reconnect_min_s,
                  c.reconnect_max_s);
    sink.add_at("recovery.reconnect_max_s", b);
  }
  r.finish();
  return sink.count() == before;
}

}  // namespace ats::station::detail

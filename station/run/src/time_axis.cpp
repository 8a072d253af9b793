// time_axis.cpp — a resumed run's time axis (time_axis.hpp).
#include "ats/station/run/time_axis.hpp"

#include "ats/input/number_text.hpp"

#include <algorithm>
#include <cmath>

namespace ats::station {

namespace {
// Grid index arithmetic tolerates this much float error, in intervals.
constexpr double kGridEpsilon = 1e-9;

std::string secs(double s) { return input::number_text("%.1f s", s); }
}  // namespace

double clock_rate(const std::string& clock) {
  if (clock == "real") return 1.0;
  if (clock.rfind("rig-scaled x", 0) == 0) return std::max(0.0, std::atof(clock.c_str() + 12));
  return 0.0;  // stepped: no time passes without a station
}

TimeAxisContinuation continue_time_axis(const TimeAxisInput& in) {
  TimeAxisContinuation out;
  std::optional<double> t;
  if (in.last && in.last->clock == in.clock) {
    std::optional<double> cont;
    if (in.clock == "real" && in.last->epoch_unix_s) cont = in.unix_now_s - *in.last->epoch_unix_s;
    else if (in.clock != "real" && in.last->epoch_clock_s) cont = in.clock_now_s - *in.last->epoch_clock_s;
    if (cont && *cont >= in.last_stored_s) {
      t = cont;
      out.exact = true;
      out.how = "time axis continued on the " + in.clock + " clock";
    }
  }
  if (!t) {
    double gap = 0.0;
    t = in.last_stored_s;
    if (in.last && in.last->heartbeat_time_s && in.last->heartbeat_unix_s) {
      gap = std::max(0.0, in.unix_now_s - *in.last->heartbeat_unix_s) * clock_rate(in.last->clock);
      t = *in.last->heartbeat_time_s + gap;  // never before what is stored: below
    }
    out.how = in.last ? "time axis estimated from the last heartbeat (" + secs(gap) + " of run time since, " +
                            in.last->clock + " -> " + in.clock + ")"
                      : "time axis continued after the last stored row (no session record)";
  }
  out.t_now_s = std::max(*t, in.last_stored_s);
  const std::uint64_t after_last = in.last_k ? static_cast<std::uint64_t>(*in.last_k + 1) : 0;
  const double k_now = std::ceil(out.t_now_s / in.interval_s - kGridEpsilon);
  std::uint64_t next = std::max<std::uint64_t>(after_last, k_now > 0 ? static_cast<std::uint64_t>(k_now) : 0);
  // Strictly after every stored time (chamber_log is keyed on time_s).
  while (static_cast<double>(next) * in.interval_s <= in.last_stored_s + kGridEpsilon * in.interval_s &&
         (in.last_k || in.last_stored_s > 0.0))
    ++next;
  out.next_k = next;
  out.skipped = next - after_last;
  out.epoch_s = in.clock_now_s - out.t_now_s;
  return out;
}

}  // namespace ats::station

// chamber.cpp — the Chamber interface's defaults and its verified setpoint write.
#include "ats/thermal/chamber.hpp"

#include "ats/thermal/chamber_check.hpp"

#include <cmath>
#include <cstdio>

namespace ats::thermal {

Result<double> Chamber::read_setpoint_c() {
  auto r = read();
  if (!r) return std::unexpected(r.error());
  return r.value().setpoint_c;
}

double Chamber::setpoint_resolution_c(double) const { return 1e-6; }

// held = read back after the write;  ok ⇔ |held − written| ≤ resolution(written)
Result<double> Chamber::apply_setpoint_c(double setpoint_c) {
  if (auto st = write_setpoint_c(setpoint_c); !st) return std::unexpected(st.error());
  auto held = read_setpoint_c();
  if (!held) return held;
  const double res_c = setpoint_resolution_c(setpoint_c);
  if (std::isfinite(held.value()) && std::abs(held.value() - setpoint_c) <= res_c) return held;
  char b[224];
  std::snprintf(b, sizeof b, "%s: wrote setpoint %+.3f °C, the controller holds %+.6g °C (resolution %.3g °C)",
                endpoint().c_str(), setpoint_c, held.value(), res_c);
  std::string cause = explain_implausible_reading();
  if (cause.empty()) cause = generic_map_mismatch_causes();
  return fatal(std::string(b) + "; likely cause: " + cause);
}

}  // namespace ats::thermal

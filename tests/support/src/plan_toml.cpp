// plan_toml.cpp — two_device_plan_toml: the engine tests' plan text.
#include "ats/test/plan_toml.hpp"

#include <sstream>

namespace ats::test {

std::string two_device_plan_toml(const TwoDevicePlan& p) {
  std::ostringstream t;
  t << "[station]\nid = \"" << p.station_id << "\"\noperator = \"" << p.operator_name << "\"\n"
    << "[chamber]\ntransport = \"tcp\"\nhost = \"127.0.0.1\"\nregister_map = \"watlow-f4t\"\n"
    << "outage_to_safe_s = " << p.outage_to_safe_s << "\n"
    << "[scanner]\ndevice = \"/tmp/unused\"\nnplc = 1\nchannels = [101, 102, 103]\nfixture_channel = 103\n";
  for (const int n : {1, 2})
    t << "[[devices]]\nserial = \"" << p.serial_prefix << "-" << n << "\"\nmodel = \"QA-3000\"\nlot = \"" << p.lot
      << "\"\noutput_channel = " << 100 + n << "\nload_ohm = 1000.0\n";
  t << "[profile]\nstart_temp_c = 20\n"
    << "[[profile.segments]]\nkind = \"ramp\"\ntarget_c = " << p.ramp_target_c
    << "\nrate_c_per_min = " << p.ramp_rate_c_per_min << "\n"
    << "[[profile.segments]]\nkind = \"hold\"\nduration_s = " << p.hold_s << "\n"
    << "[sampling]\ninterval_s = " << p.interval_s << "\n"
    << kRigLimitsToml;
  if (p.cascade) t << "[control]\nmode = \"cascade\"\n";
  t << "[safe_state]\naction = \"go_to_safe_temp\"\nsafe_temp_c = 20\nsafe_hold_s = 600\nresume_when_clear = true\n";
  return t.str();
}

}  // namespace ats::test

#include "ats/station/run/run_sample.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace ats::station {

namespace {
// A settled positioner must be within this of the target, degrees (a
// dividing head repeats to arc-seconds; 0.05° is far looser, and still maps
// to |Δa_i| < 1e-6 g near 0°/180°).
constexpr double kAngleTolerance_deg = 0.05;
// Settling may take this many times the plan's settle_s before it is a fault.
constexpr double kSettleTimeoutFactor = 5.0;
// Poll the positioner this many times per settle_s (each poll is a query,
// and in stepped time an advance of the rig: keep them few).
constexpr double kSettlePollsPerSettle = 4.0;

bool same_angle(double a, double b) { return std::abs(a - b) < 1e-9; }

thermal::Status worse(const thermal::Status& a, const thermal::Status& b) {
  if (!b.has_value() && (a.has_value() || kind_of(b) == thermal::OutcomeKind::fatal)) return b;
  return a;
}
}  // namespace

void Sampler::retry_faulted(Scan& scan, RunSample& sample, thermal::Status& worst) {
  for (int ch : scan.faulted_channels()) {
    if (std::find(used_channels_.begin(), used_channels_.end(), ch) == used_channels_.end()) continue;
    for (int attempt = 0; attempt < plan_.recovery.channel_retries && scan.fault(ch); ++attempt) {
      auto again = scanner_.read_channel(ch);
      if (again) {
        scan.replace(again.value());
      } else {
        sample.errors.push_back("channel " + std::to_string(ch) + " retry: " + again.error().message);
        worst = worse(worst, thermal::status_of(again));
        sample.scanner_status = worse(sample.scanner_status, thermal::status_of(again));
        break;
      }
    }
    if (auto why = scan.fault(ch)) sample.channel_faults.push_back({ch, *why});
  }
}

std::vector<double> sample_angles_deg(const Plan& plan) {
  if (plan.positioner) return plan.positioner->positions_deg;
  return {std::nan("")};  // one pass; each device at its own fixed orientation
}

Sampler::Sampler(const Plan& plan, Scanner& scanner, Positioner* positioner, thermal::Clock& clock)
    : plan_(plan), scanner_(scanner), positioner_(positioner), clock_(clock), angles_deg_(sample_angles_deg(plan)) {
  const ScanConfig c = scan_config(plan);
  used_channels_ = c.volts_channels;
  used_channels_.insert(used_channels_.end(), c.temp_channels.begin(), c.temp_channels.end());
}

ScanConfig Sampler::scan_config(const Plan& plan) {
  ScanConfig c;
  std::set<int> volts, temps;
  for (const auto& d : plan.devices) {
    volts.insert(d.output_channel);
    if (d.temp_channel) temps.insert(*d.temp_channel);
  }
  if (plan.fixture_channel) temps.insert(*plan.fixture_channel);
  c.volts_channels.assign(volts.begin(), volts.end());
  c.temp_channels.assign(temps.begin(), temps.end());
  c.nplc = plan.scanner.nplc;
  return c;
}

thermal::Status Sampler::take(RunSample& sample, LinksUp up) {
  thermal::Status worst;
  for (double angle : angles_deg_) {
    const bool fixed = std::isnan(angle);
    bool position_ok = up.scanner && (up.positioner || fixed || positioner_ == nullptr);
    if (position_ok && !fixed && positioner_ != nullptr) {
      thermal::Status moved = positioner_->move_to_deg(angle);
      if (moved) {
        const double settle_s = plan_.positioner->settle_s;
        moved = wait_until_settled(*positioner_, clock_, angle, kAngleTolerance_deg,
                                   std::max(1.0, settle_s * kSettleTimeoutFactor),
                                   std::max(0.01, settle_s / kSettlePollsPerSettle));
      }
      if (!moved) {
        sample.errors.push_back("positioner at " + std::to_string(angle) + "°: " + moved.error().message);
        worst = worse(worst, moved);
        sample.positioner_status = worse(sample.positioner_status, moved);
        position_ok = false;
      }
    }
    std::optional<Scan> scan;
    if (position_ok) {
      auto r = scanner_.scan();
      if (r) {
        scan = r.value();
      } else {
        sample.errors.push_back("scan: " + r.error().message);
        worst = worse(worst, thermal::status_of(r));
        sample.scanner_status = worse(sample.scanner_status, thermal::status_of(r));
      }
    }
    if (scan) retry_faulted(*scan, sample, worst);
    if (scan && plan_.fixture_channel && !sample.fixture_temp_c)
      sample.fixture_temp_c = scan->value(*plan_.fixture_channel);
    for (std::size_t i = 0; i < plan_.devices.size(); ++i) {
      const DeviceSpec& d = plan_.devices[i];
      double at_deg = angle;
      if (fixed) {
        at_deg = d.positions_deg.empty() ? 0.0 : d.positions_deg.front();
      } else if (std::none_of(d.positions_deg.begin(), d.positions_deg.end(),
                              [&](double p) { return same_angle(p, angle); })) {
        continue;  // this device is not read at this angle
      }
      DeviceSampleReading r;
      r.device_index = static_cast<int>(i);
      r.output_channel = d.output_channel;
      r.position_deg = at_deg;
      r.a_i_g = gravity_at_angle(at_deg).a_i_g;
      if (scan) {
        r.volts = scan->value(d.output_channel);
        if (r.volts && d.load_ohm > 0.0) r.output_ma = *r.volts / d.load_ohm * 1000.0;
        if (d.temp_channel) {
          r.temp_c = scan->value(*d.temp_channel);
          r.temp_channel = d.temp_channel;
        } else if (plan_.fixture_channel) {
          r.temp_c = scan->value(*plan_.fixture_channel);
          r.temp_channel = plan_.fixture_channel;
        }
      }
      sample.readings.push_back(r);
    }
  }
  return worst;
}

}  // namespace ats::station

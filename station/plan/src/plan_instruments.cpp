// plan_instruments.cpp — [scanner], [positioner] and [[devices]] sections of a plan.
#include "ats/station/plan/plan_sections.hpp"

#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/input/number_text.hpp"
#include "ats/station/instruments/line_link.hpp"

#include <algorithm>
#include <cmath>

namespace ats::station::detail {

namespace {

std::string fmt(double v) { return input::number_text("%g", v); }

}  // namespace

int read_baud(TableReader& r, int fallback) {
  const int baud = r.integer_or("baud", fallback, int_in_range("a bit rate in baud", kSerialBaudRates.front(),
                                                               kSerialBaudRates.back()));
  if (r.has("baud") && !serial_baud_supported(baud))
    r.error_at("baud", "expected one of the serial-line rates " + choices_text(kSerialBaudRates) + " baud, got " +
                           std::to_string(baud));
  return baud;
}

namespace {

/// `device` of an instrument table: a serial path (with its `baud`) or
/// "tcp://host:port" (checked here; no `baud`). Errors go to the keys.
std::string read_instrument_endpoint(TableReader& r, int& baud, int fallback_baud) {
  std::string device = r.required_string("device", "a serial device path or tcp://host:port").value_or("");
  if (!is_tcp_endpoint(device)) {
    baud = read_baud(r, fallback_baud);
    return device;
  }
  if (auto a = parse_tcp_endpoint(device); !a) r.error_at("device", a.error().message);
  if (r.has("baud")) r.error_at("baud", "a tcp:// device has no bit rate; give baud for a serial device only");
  r.allow("baud");
  baud = fallback_baud;
  return device;
}

}  // namespace

NumberRule temperature_rule() { return in_range("a temperature in °C", -100.0, 200.0); }
NumberRule channel_rule() {
  return int_in_range("a scanner channel number", kScannerFirstSlot * 100 + 1,
                      kScannerLastSlot * 100 + kScannerChannelsPerSlot);
}
NumberRule angle_rule() { return in_range("an angle in degrees", -360.0, 360.0); }

bool read_scanner(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("scanner", true);
  if (!t) return false;
  TableReader r(*t, "scanner", sink);
  ScannerConfig& s = plan.scanner;
  s.device = read_instrument_endpoint(r, s.baud, 115200);
  // The driver's own tables (instrument_settings.hpp): what passes here configures at connect.
  s.nplc = r.number_or("nplc", 10.0, positive("an integration time in power-line cycles"));
  if (r.has("nplc") && !scanner_nplc_allowed(s.nplc))
    sink.add_at("scanner.nplc", "expected one of the scanner's integration times " +
                                    choices_text(kScannerNplcChoices) + " power-line cycles, got " + fmt(s.nplc));
  s.mains_hz = r.number_or("mains_hz", 50.0, in_range("a mains frequency in Hz", 50.0, 60.0));
  if (!is_one_of(s.mains_hz, kMainsFrequenciesHz))
    sink.add_at("scanner.mains_hz", "expected " + choices_text(kMainsFrequenciesHz) + " Hz, got " + fmt(s.mains_hz));
  s.settle_ms = r.number_or("settle_ms", 20.0, in_range("a settling time per channel in ms", 0.0, 10000.0));
  if (auto ch = r.integer_list("channels", channel_rule())) s.channels = *ch;
  plan.fixture_channel = r.integer("fixture_channel", channel_rule());
  r.finish();
  return sink.clean_since(before);
}

bool read_positioner(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const toml::table* t = root.sub_table("positioner", false);
  if (!t) return sink.clean_since(before);
  TableReader r(*t, "positioner", sink);
  PositionerConfig p;
  p.device = read_instrument_endpoint(r, p.baud, 9600);
  p.settle_s = r.number_or("settle_s", 2.0, in_range("a move-and-settle time in s", 0.0, 600.0));
  if (!r.has("positions_deg")) {
    r.allow("positions_deg");
    r.missing("positions_deg", "an array of angles in degrees, e.g. [0, 180]");
  } else if (auto pos = r.number_list("positions_deg", angle_rule())) {
    p.positions_deg = *pos;
    if (pos->empty()) sink.add_at("positioner.positions_deg", "expected at least one angle in degrees, got []");
    for (std::size_t i = 0; i < pos->size(); ++i)
      for (std::size_t j = 0; j < i; ++j)
        if ((*pos)[i] == (*pos)[j])
          sink.add_at("positioner.positions_deg[" + std::to_string(i) + "]",
                      "angle " + fmt((*pos)[i]) + "° is listed twice; each angle once");
  }
  r.finish();
  plan.positioner = p;
  return sink.clean_since(before);
}

bool read_devices(TableReader& root, Plan& plan, PlanErrorSink& sink) {
  const std::size_t before = sink.count();
  const auto tables = root.table_array("devices", true);
  for (std::size_t i = 0; i < tables.size(); ++i) {
    if (!tables[i]) continue;
    const std::string prefix = "devices[" + std::to_string(i) + "]";
    TableReader r(*tables[i], prefix, sink);
    DeviceSpec d;
    d.serial = r.required_string("serial", "a serial number string").value_or("");
    d.model = r.required_string("model", "a model string").value_or("");
    d.lot = r.required_string("lot", "a lot string").value_or("");
    d.output_channel = r.required_integer("output_channel", channel_rule()).value_or(0);
    if (auto tc = r.integer("temp_channel", channel_rule())) d.temp_channel = static_cast<int>(*tc);
    d.load_ohm = r.required_number("load_ohm", positive("a number of ohms")).value_or(0.0);

    const bool has_positions = r.has("positions_deg");
    const bool has_orientation = r.has("orientation_deg");
    std::optional<std::vector<double>> positions = r.number_list("positions_deg", angle_rule());
    std::optional<double> orientation = r.number("orientation_deg", angle_rule());
    if (has_positions && has_orientation) {
      sink.add_at(prefix + ".orientation_deg", "give either orientation_deg (one fixed angle) or positions_deg, not both");
    } else if (plan.positioner) {
      const auto& avail = plan.positioner->positions_deg;
      if (has_orientation) {
        sink.add_at(prefix + ".orientation_deg",
                    "orientation_deg fixes one angle without a positioner; with a [positioner] use positions_deg");
      } else if (positions) {
        if (positions->empty()) sink.add_at(prefix + ".positions_deg", "expected at least one angle in degrees, got []");
        for (std::size_t k = 0; k < positions->size(); ++k) {
          if (std::find(avail.begin(), avail.end(), (*positions)[k]) == avail.end())
            sink.add_at(prefix + ".positions_deg[" + std::to_string(k) + "]",
                        "angle " + fmt((*positions)[k]) + "° is not one of positioner.positions_deg");
        }
        d.positions_deg = *positions;
      } else {
        d.positions_deg = avail;
      }
    } else {
      if (positions && positions->size() > 1) {
        sink.add_at(prefix + ".positions_deg",
                    "two or more positions need a [positioner] section; without one give a single fixed angle");
      } else if (positions && positions->empty()) {
        sink.add_at(prefix + ".positions_deg", "expected one angle in degrees, got []");
      } else if (positions) {
        d.positions_deg = *positions;
      } else {
        d.positions_deg = {orientation.value_or(0.0)};
      }
    }
    r.finish();
    plan.devices.push_back(std::move(d));
  }
  return sink.clean_since(before);
}

}  // namespace ats::station::detail

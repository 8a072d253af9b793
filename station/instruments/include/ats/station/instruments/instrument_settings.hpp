// instrument_settings.hpp — the settings each instrument driver accepts: one table.
//
// The SCPI scanner driver (scanner.cpp validate()), the serial-line driver
// (serial_port.cpp), the scanner simulator (station/rig) and plan validation
// (station/plan) all read these, so a plan that `ats plan validate` accepts is
// configured without a refusal at connect, and the simulator refuses exactly what
// the driver refuses. Values follow the Keysight 34970A / 34972A / DAQ970A family
// (docs/instruments.md) and the POSIX termios speeds.
#pragma once

#include <array>
#include <span>
#include <string>

namespace ats::station {

/// Integration times the scanner accepts for DC volts and temperature, power-line cycles.
inline constexpr std::array<double, 8> kScannerNplcChoices{0.02, 0.2, 1, 2, 10, 20, 100, 200};
/// DC volts ranges the scanner accepts (CONF:VOLT:DC <range>), V.
inline constexpr std::array<double, 5> kScannerVoltsRangesV{0.1, 1, 10, 100, 300};
/// Mains frequencies the integration time is counted in, Hz.
inline constexpr std::array<double, 2> kMainsFrequenciesHz{50, 60};
/// Serial-line bit rates the termios driver sets (other rates are refused at open).
inline constexpr std::array<int, 9> kSerialBaudRates{1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400};

/// Scanner channels: slot 1..3 × 100 + slot channel 01..40 (101..140, 201..240, 301..340).
inline constexpr int kScannerFirstSlot = 1;
inline constexpr int kScannerLastSlot = 3;
inline constexpr int kScannerChannelsPerSlot = 40;

/// True when `value` is one of `choices` (relative tolerance 1e-9: a decimal written
/// in a plan, "0.2", and the table's 0.2 are the same setting).
bool is_one_of(double value, std::span<const double> choices);

bool scanner_nplc_allowed(double nplc);
bool scanner_range_allowed(double range_v);
bool scanner_channel_exists(int channel);
bool serial_baud_supported(int baud);

/// "0.02, 0.2, 1, 2, 10, 20, 100 or 200" for messages.
std::string choices_text(std::span<const double> choices);
std::string choices_text(std::span<const int> choices);
/// "101…140, 201…240 or 301…340".
std::string scanner_channels_text();

}  // namespace ats::station

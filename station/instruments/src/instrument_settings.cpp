// instrument_settings.cpp — membership tests and message text for the settings table.
#include "ats/station/instruments/instrument_settings.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ats::station {
namespace {

std::string fmt(double v) {
  std::ostringstream out;  // shortest of 6 significant digits: 0.02, 200
  out << v;
  return out.str();
}

template <class T, class F>
std::string join_or(std::span<const T> items, F&& text) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += i + 1 == items.size() ? " or " : ", ";
    out += text(items[i]);
  }
  return out;
}

}  // namespace

bool is_one_of(double value, std::span<const double> choices) {
  constexpr double kSameSettingRel = 1e-9;
  return std::any_of(choices.begin(), choices.end(),
                     [value](double c) { return std::abs(c - value) <= kSameSettingRel * std::abs(c); });
}

bool scanner_nplc_allowed(double nplc) { return is_one_of(nplc, kScannerNplcChoices); }
bool scanner_range_allowed(double range_v) { return is_one_of(range_v, kScannerVoltsRangesV); }

bool scanner_channel_exists(int channel) {
  const int slot = channel / 100, within = channel % 100;
  return slot >= kScannerFirstSlot && slot <= kScannerLastSlot && within >= 1 && within <= kScannerChannelsPerSlot;
}

bool serial_baud_supported(int baud) {
  return std::find(kSerialBaudRates.begin(), kSerialBaudRates.end(), baud) != kSerialBaudRates.end();
}

std::string choices_text(std::span<const double> choices) { return join_or(choices, fmt); }
std::string choices_text(std::span<const int> choices) {
  return join_or(choices, [](int v) { return std::to_string(v); });
}

std::string scanner_channels_text() {
  std::string out;
  for (int s = kScannerFirstSlot; s <= kScannerLastSlot; ++s) {
    if (s > kScannerFirstSlot) out += s == kScannerLastSlot ? " or " : ", ";
    out += std::to_string(s * 100 + 1) + "…" + std::to_string(s * 100 + kScannerChannelsPerSlot);
  }
  return out;
}

}  // namespace ats::station

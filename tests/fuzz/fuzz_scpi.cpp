// fuzz_scpi.cpp — what an instrument can say: SCPI replies and command lines on any bytes.
//
// The same line goes through every parser the drivers and simulators apply to a
// line from the wire. Properties: numbers are finite; a reading list has exactly
// the count asked for; a channel list has at most kMaxChannels entries and comes
// back unchanged (as a set) through format → parse; error-queue replies keep their
// code; every error message and printable() of the line is one printable line.
#include "harness.hpp"

#include "ats/station/instruments/scpi.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

namespace ats::fuzz {

int fuzz_scpi(const std::uint8_t* data, std::size_t size) {
  namespace scpi = station::scpi;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  require_one_line(scpi::printable(line), "printable(line)");

  if (const auto v = scpi::parse_number(line)) require(std::isfinite(*v), "parse_number gave a non-finite value");

  const std::size_t fields = static_cast<std::size_t>(std::count(line.begin(), line.end(), ',')) + 1;
  for (const std::size_t expected : {fields, std::size_t{1}, std::size_t{8}}) {
    const auto readings = scpi::parse_readings(line, expected);
    if (readings) {
      require(readings->size() == expected, "reading list of the wrong length");
      for (double v : *readings) require(std::isfinite(v), "non-finite reading");
    } else {
      require_one_line(readings.error().message, "parse_readings error");
    }
  }

  const auto channels = scpi::parse_channel_list(line);
  if (channels) {
    require(channels->size() <= scpi::kMaxChannels, "more channels than kMaxChannels");
    const auto again = scpi::parse_channel_list(scpi::format_channel_list(*channels));
    require(again.has_value(), "formatted channel list does not parse");
    require(std::set<int>(again->begin(), again->end()) == std::set<int>(channels->begin(), channels->end()),
            "channel list changed through format -> parse");
  } else {
    require_one_line(channels.error().message, "parse_channel_list error");
  }

  if (const auto e = scpi::parse_queue_error(line)) {
    const auto again = scpi::parse_queue_error(scpi::format_queue_error(*e));
    require(again && again->code == e->code, "error-queue code changed through format -> parse");
  }

  const auto cmd = scpi::parse_command(line);
  (void)scpi::header_matches(cmd.header, "[SENSe:]VOLTage[:DC]:NPLCycles");
  (void)scpi::header_matches(cmd.header, "ROUTe:SCAN");
  (void)scpi::split_channel_list(cmd.args);
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_scpi)

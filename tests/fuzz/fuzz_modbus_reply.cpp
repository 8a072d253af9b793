// fuzz_modbus_reply.cpp — what a controller can answer: register words decoded into a reading.
//
// Input: byte 0 picks a register map (the shipped maps, plus one with every 32-bit
// integer encoding and both word orders); the rest are the 16-bit words of the
// replies to the driver's read plan (plan_reads), big-endian, zero-filled when short.
// decode_block() — the code ModbusChamber::read() runs on every reply — decodes them.
// Properties: the run flag is exactly "raw == run_value"; the alarm word is the raw
// value; an integer-encoded temperature read back and written again (encode_value)
// gives the same register words, so a setpoint echoed by the station never drifts.
#include "harness.hpp"

#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/register_map_codec.hpp"

#include <cmath>
#include <filesystem>
#include <vector>

namespace ats::fuzz {
namespace {

constexpr const char* kWideIntegerMap = R"(
[controller]
model = "fuzz: 32-bit integer encodings"
source = "tests/fuzz/fuzz_modbus_reply.cpp"
verified = false
[pv]
address = 10
encoding = "int32"
word_order = "little"
decimals = 2
access = "read_only"
units = "degF"
[setpoint]
address = 12
encoding = "uint32"
word_order = "big"
scale = 0.001
access = "read_write"
units = "degC"
[product_temp]
address = 14
type = "holding"
encoding = "uint16"
decimals = 1
access = "read_only"
units = "degC"
[ramp_rate]
address = 15
encoding = "int16"
decimals = 1
access = "read_write"
units = "degC_per_h"
[run]
address = 16
encoding = "int32"
word_order = "big"
access = "read_write"
units = "none"
run_value = -7
stop_value = 70000
[alarm]
address = 18
encoding = "uint32"
word_order = "little"
access = "read_only"
units = "none"
)";

std::vector<thermal::RegisterMap> load_maps() {
  std::vector<thermal::RegisterMap> maps;
  for (const auto& name : thermal::builtin_register_map_names()) {
    auto m = thermal::load_register_map(thermal::builtin_register_map_dir() + "/" + name + ".toml");
    if (!m) throw std::runtime_error("fuzz_modbus_reply: " + m.error().message);
    maps.push_back(std::move(*m));
  }
  auto wide = thermal::parse_register_map(kWideIntegerMap, "fuzz-wide.toml");
  if (!wide) throw std::runtime_error("fuzz_modbus_reply: " + wide.error().message);
  maps.push_back(std::move(*wide));
  return maps;
}

void check_round_trip(const thermal::RegisterSpec& spec, const std::uint16_t* w) {
  if (spec.encoding == thermal::Encoding::float32) return;  // °F <-> °C is not exact in float32
  const double v = thermal::decode_value(spec, w);
  require(std::isfinite(v), spec.name + ": integer encoding decoded to a non-finite value");
  const auto again = thermal::encode_value(spec, v);
  require(again.has_value(), spec.name + ": a value read cannot be written back: " +
                                 (again ? std::string() : again.error().message));
  for (int k = 0; k < spec.word_count(); ++k)
    require((*again)[static_cast<std::size_t>(k)] == w[k], spec.name + ": read-back words differ from the reply");
}

}  // namespace

int fuzz_modbus_reply(const std::uint8_t* data, std::size_t size) {
  static const std::vector<thermal::RegisterMap> maps = load_maps();
  if (size == 0) return 0;
  const thermal::RegisterMap& map = maps[data[0] % maps.size()];
  std::size_t at = 1;
  auto byte_at = [&](std::size_t i) -> unsigned { return i < size ? data[i] : 0u; };
  auto next_word = [&]() {
    const auto w = static_cast<std::uint16_t>((byte_at(at) << 8) | byte_at(at + 1));
    at += 2;
    return w;
  };
  thermal::ChamberReading reading;
  for (const thermal::ReadBlock& block : thermal::plan_reads(map)) {
    std::vector<std::uint16_t> words(static_cast<std::size_t>(block.count));
    for (auto& w : words) w = next_word();
    thermal::decode_block(map, block, words.data(), reading);
    for (const thermal::RegisterSpec* v : block.vars) {
      const std::uint16_t* w = words.data() + (v->address - block.address);
      if (v == &map.run.reg) {
        require(reading.running == (thermal::decode_raw(*v, w) == map.run.run_value), "run flag");
      } else if (map.alarm && v == &*map.alarm) {
        require(reading.alarm_bits == static_cast<std::uint32_t>(thermal::decode_raw(*v, w)), "alarm word");
      } else if (v == &map.pv || v == &map.setpoint || (map.product_temp && v == &*map.product_temp)) {
        check_round_trip(*v, w);
      }
    }
  }
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_modbus_reply)

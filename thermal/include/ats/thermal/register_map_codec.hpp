// register_map_codec.hpp — values ↔ 16-bit register words for one RegisterSpec.
//
// Model (DOMAIN.md "Controller register maps"):
//   value_units = raw · scale,   raw = int16 | uint16 | int32 | uint32 | float32
//   value_c     = to_canonical(value_units)   (°C for temperatures, °C/min for rates)
// 32-bit raws span two registers in the spec's word order (big = ABCD, little = CDAB).
#pragma once

#include "ats/thermal/error.hpp"
#include "ats/thermal/register_map.hpp"

#include <cstdint>
#include <vector>

namespace ats::thermal {

/// Most registers one Modbus read (FC 03 / FC 04) may ask for (Modbus spec).
inline constexpr int kModbusMaxReadCount = 125;

/// Canonical (°C, °C/min, or plain number for Units::none) → register units.
double from_canonical(Units units, double canonical_value);
/// Register units → canonical (°C, °C/min, or plain number).
double to_canonical(Units units, double value_units);

/// Encode `canonical_value` into spec.word_count() words. Integer encodings
/// round to the nearest raw step. Fails fatal when the value is not finite
/// or the raw value is outside the encoding's range (names the register).
[[nodiscard]] Result<std::vector<std::uint16_t>> encode_value(const RegisterSpec& spec, double canonical_value);

/// Encode a raw integer (run/stop values, alarm words) without scaling or
/// unit conversion. Fails fatal when it does not fit the encoding.
[[nodiscard]] Result<std::vector<std::uint16_t>> encode_raw(const RegisterSpec& spec, std::int64_t raw);

/// Decode spec.word_count() words at `words` into the canonical value.
double decode_value(const RegisterSpec& spec, const std::uint16_t* words);

/// Decode words into the raw integer (float32: truncated toward zero).
std::int64_t decode_raw(const RegisterSpec& spec, const std::uint16_t* words);

/// Words of a 32-bit pattern in the given order: big → {hi, lo}, little → {lo, hi}.
void split_u32(std::uint32_t bits, WordOrder order, std::uint16_t* out);
std::uint32_t join_u32(const std::uint16_t* words, WordOrder order);

}  // namespace ats::thermal

// register_map_codec.cpp — values ↔ register words (equations in register_map_codec.hpp).
#include "ats/thermal/register_map_codec.hpp"

#include <bit>
#include <cmath>
#include <limits>
#include <sstream>

namespace ats::thermal {

// °F = °C · 9/5 + 32;  rate °F/min = rate °C/min · 9/5;  rate °C/h = rate °C/min · 60.
double from_canonical(Units units, double v) {
  switch (units) {
    case Units::deg_f: return v * 9.0 / 5.0 + 32.0;
    case Units::deg_f_per_min: return v * 9.0 / 5.0;
    case Units::deg_c_per_h: return v * 60.0;
    default: return v;
  }
}

double to_canonical(Units units, double v) {
  switch (units) {
    case Units::deg_f: return (v - 32.0) * 5.0 / 9.0;
    case Units::deg_f_per_min: return v * 5.0 / 9.0;
    case Units::deg_c_per_h: return v / 60.0;
    default: return v;
  }
}

void split_u32(std::uint32_t bits, WordOrder order, std::uint16_t* out) {
  const auto hi = static_cast<std::uint16_t>(bits >> 16);
  const auto lo = static_cast<std::uint16_t>(bits & 0xFFFFu);
  out[0] = order == WordOrder::big ? hi : lo;
  out[1] = order == WordOrder::big ? lo : hi;
}

std::uint32_t join_u32(const std::uint16_t* w, WordOrder order) {
  const std::uint32_t hi = order == WordOrder::big ? w[0] : w[1];
  const std::uint32_t lo = order == WordOrder::big ? w[1] : w[0];
  return (hi << 16) | lo;
}

namespace {

std::unexpected<Error> range_error(const RegisterSpec& spec, double value, const char* what) {
  std::ostringstream s;
  s << "register " << spec.name << " (" << spec.address << "): value " << value << ' ' << what;
  return fatal(s.str());
}

bool fits(Encoding e, std::int64_t raw) {
  switch (e) {
    case Encoding::int16: return raw >= -32768 && raw <= 32767;
    case Encoding::uint16: return raw >= 0 && raw <= 65535;
    case Encoding::int32: return raw >= std::numeric_limits<std::int32_t>::min() &&
                                 raw <= std::numeric_limits<std::int32_t>::max();
    case Encoding::uint32: return raw >= 0 && raw <= 4294967295LL;
    case Encoding::float32: return true;
  }
  return false;
}

std::vector<std::uint16_t> words_of_int(const RegisterSpec& spec, std::int64_t raw) {
  std::vector<std::uint16_t> w(static_cast<size_t>(spec.word_count()));
  if (spec.word_count() == 1) {
    w[0] = static_cast<std::uint16_t>(raw & 0xFFFF);
  } else {
    split_u32(static_cast<std::uint32_t>(raw & 0xFFFFFFFFLL), spec.word_order, w.data());
  }
  return w;
}

}  // namespace

Result<std::vector<std::uint16_t>> encode_value(const RegisterSpec& spec, double canonical_value) {
  if (!std::isfinite(canonical_value)) return range_error(spec, canonical_value, "is not finite");
  const double units_value = from_canonical(spec.units, canonical_value);
  const double raw_value = units_value / spec.scale;
  if (spec.encoding == Encoding::float32) {
    const auto f = static_cast<float>(raw_value);
    if (!std::isfinite(f)) return range_error(spec, canonical_value, "overflows float32");
    std::vector<std::uint16_t> w(2);
    split_u32(std::bit_cast<std::uint32_t>(f), spec.word_order, w.data());
    return w;
  }
  const double rounded = std::nearbyint(raw_value);
  if (std::fabs(rounded) > 9.0e18 || !fits(spec.encoding, static_cast<std::int64_t>(rounded)))
    return range_error(spec, canonical_value, "does not fit the register encoding");
  return words_of_int(spec, static_cast<std::int64_t>(rounded));
}

Result<std::vector<std::uint16_t>> encode_raw(const RegisterSpec& spec, std::int64_t raw) {
  if (spec.encoding == Encoding::float32) {
    std::vector<std::uint16_t> w(2);
    split_u32(std::bit_cast<std::uint32_t>(static_cast<float>(raw)), spec.word_order, w.data());
    return w;
  }
  if (!fits(spec.encoding, raw))
    return range_error(spec, static_cast<double>(raw), "does not fit the register encoding");
  return words_of_int(spec, raw);
}

std::int64_t decode_raw(const RegisterSpec& spec, const std::uint16_t* w) {
  switch (spec.encoding) {
    case Encoding::int16: return static_cast<std::int16_t>(w[0]);
    case Encoding::uint16: return w[0];
    case Encoding::int32: return static_cast<std::int32_t>(join_u32(w, spec.word_order));
    case Encoding::uint32: return join_u32(w, spec.word_order);
    case Encoding::float32: {
      const float f = std::bit_cast<float>(join_u32(w, spec.word_order));
      return std::isfinite(f) && std::fabs(f) < 9.0e18f ? static_cast<std::int64_t>(f) : 0;
    }
  }
  return 0;
}

double decode_value(const RegisterSpec& spec, const std::uint16_t* w) {
  double raw = 0.0;
  if (spec.encoding == Encoding::float32) {
    raw = static_cast<double>(std::bit_cast<float>(join_u32(w, spec.word_order)));
  } else {
    raw = static_cast<double>(decode_raw(spec, w));
  }
  return to_canonical(spec.units, raw * spec.scale);
}

}  // namespace ats::thermal

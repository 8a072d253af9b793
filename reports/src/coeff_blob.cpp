// coeff_blob.cpp — encode / decode the coefficient blob, formats 1 and 2 (layout in coeff_blob.hpp).
#include "ats/reports/coeff_blob.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace ats::reports {
namespace {

// Byte offsets of the fixed header; must match reports/firmware/ats_coeff.c.
constexpr std::size_t kOffVersion = 4, kOffNBias = 6, kOffNScale = 7, kOffTotalLen = 8,
                      kOffReserved = 12, kOffSerial = 16, kOffModel = 48, kOffUnit = 80,
                      kOffGuid = 88, kOffFitId = 136, kOffCreated = 144, kOffTRef = 152,
                      kOffCalMin = 160, kOffCalMax = 168, kOffK1Ref = 176, kOffTau = 184,
                      kOffHyst = 192, kOffRateCoeff = 200, kOffRateWindow = 208, kOffDeadband = 216;
constexpr std::size_t kSerialBytes = 32, kModelBytes = 32, kUnitBytes = 8, kGuidBytes = 48;
static_assert(kOffK1Ref + 8 == kBlobHeaderBytes && kOffDeadband + 8 == kBlobHeaderBytes + kBlobV2BlockBytes);

/// Where b_0 starts: after the header (format 1) or after the format-2 block.
std::size_t coeffs_offset(std::uint16_t version) {
  return kBlobHeaderBytes + (version == kFormatV2 ? kBlobV2BlockBytes : 0);
}

/// The format-2 fields with their offsets (format 1 has none).
struct V2Field {
  std::size_t off;
  double CoefficientSet::*member;
  const char* name;
};
constexpr V2Field kV2Fields[] = {{kOffTau, &CoefficientSet::tau_s, "tau_s"},
                                 {kOffHyst, &CoefficientSet::hysteresis_g, "hysteresis_g"},
                                 {kOffRateCoeff, &CoefficientSet::rate_coeff_g_per_c_per_min, "rate_coeff_g_per_c_per_min"},
                                 {kOffRateWindow, &CoefficientSet::rate_window_s, "rate_window_s"},
                                 {kOffDeadband, &CoefficientSet::rate_deadband_c_per_min, "rate_deadband_c_per_min"}};
static_assert(kSerialBytes == kMaxSerialChars + 1 && kModelBytes == kMaxModelChars + 1 &&
              kUnitBytes == kMaxUnitChars + 1 && kGuidBytes == kMaxFitGuidChars + 1);
constexpr std::array<std::uint8_t, 4> kMagic{'A', 'T', 'S', 'C'};

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t[i] = c;
  }
  return t;
}
constexpr auto kCrcTable = make_crc_table();

void put_le(std::vector<std::uint8_t>& out, std::size_t off, std::uint64_t v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) out[off + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
std::uint64_t get_le(std::span<const std::uint8_t> b, std::size_t off, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(b[off + i]) << (8 * i);
  return v;
}
void put_f64(std::vector<std::uint8_t>& out, std::size_t off, double v) {
  put_le(out, off, std::bit_cast<std::uint64_t>(v), 8);
}
double get_f64(std::span<const std::uint8_t> b, std::size_t off) {
  return std::bit_cast<double>(get_le(b, off, 8));
}
void put_text(std::vector<std::uint8_t>& out, std::size_t off, const std::string& s) {
  std::memcpy(out.data() + off, s.data(), s.size());  // rest already zero
}

std::unexpected<CoeffError> fail(CoeffErrorCode code, std::string msg) {
  return std::unexpected(CoeffError{code, "coefficient blob: " + std::move(msg)});
}

std::string hex32(std::uint32_t v) {
  char buf[11];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

// Printable ASCII, NUL inside the field, zeros after it.
std::optional<std::string> get_text(std::span<const std::uint8_t> b, std::size_t off,
                                    std::size_t size) {
  std::size_t n = 0;
  while (n < size && b[off + n] != 0) {
    if (b[off + n] < 0x20 || b[off + n] > 0x7E) return std::nullopt;
    ++n;
  }
  if (n == size) return std::nullopt;
  for (std::size_t i = n; i < size; ++i) {
    if (b[off + i] != 0) return std::nullopt;
  }
  return std::string(reinterpret_cast<const char*>(b.data() + off), n);
}

}  // namespace

std::uint32_t crc32_ieee(std::span<const std::uint8_t> bytes) {
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::uint8_t byte : bytes) crc = kCrcTable[(crc ^ byte) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

CoeffResult<std::vector<std::uint8_t>> encode_blob(const CoefficientSet& set) {
  if (auto e = validate(set)) return std::unexpected(*e);
  const std::size_t nb = set.bias_g.size(), ns = set.scale.size();
  const std::size_t total = blob_size_bytes(nb, ns, set.format_version);
  std::vector<std::uint8_t> out(total, 0);
  std::memcpy(out.data(), kMagic.data(), kMagic.size());
  put_le(out, kOffVersion, set.format_version, 2);
  out[kOffNBias] = static_cast<std::uint8_t>(nb);
  out[kOffNScale] = static_cast<std::uint8_t>(ns);
  put_le(out, kOffTotalLen, total, 4);
  put_le(out, kOffReserved, 0, 4);
  put_text(out, kOffSerial, set.device_serial);
  put_text(out, kOffModel, set.model);
  put_text(out, kOffUnit, set.output_unit);
  put_text(out, kOffGuid, set.fit_guid);
  put_le(out, kOffFitId, set.fit_id, 8);
  put_le(out, kOffCreated, static_cast<std::uint64_t>(set.created_unix_s), 8);
  put_f64(out, kOffTRef, set.t_ref_c);
  put_f64(out, kOffCalMin, set.cal_min_c);
  put_f64(out, kOffCalMax, set.cal_max_c);
  put_f64(out, kOffK1Ref, set.k1_ref);
  if (set.format_version == kFormatV2)
    for (const V2Field& f : kV2Fields) put_f64(out, f.off, set.*f.member);
  const std::size_t coeffs = coeffs_offset(set.format_version);
  for (std::size_t k = 0; k < nb; ++k) put_f64(out, coeffs + 8 * k, set.bias_g[k]);
  for (std::size_t k = 0; k < ns; ++k) put_f64(out, coeffs + 8 * (nb + k), set.scale[k]);
  const std::size_t crc_off = total - kBlobCrcBytes;
  put_le(out, crc_off, crc32_ieee(std::span(out).first(crc_off)), 4);
  return out;
}

CoeffResult<CoefficientSet> decode_blob(std::span<const std::uint8_t> b) {
  const std::size_t min_bytes = blob_size_bytes(1, 0);
  if (b.size() < min_bytes) {
    return fail(CoeffErrorCode::too_short, std::to_string(b.size()) + " bytes, at least " +
                                               std::to_string(min_bytes) + " expected");
  }
  if (!std::equal(kMagic.begin(), kMagic.end(), b.begin())) {
    return fail(CoeffErrorCode::bad_magic, "bytes 0..3 are not \"ATSC\" (not a coefficient blob)");
  }
  const auto version = static_cast<std::uint16_t>(get_le(b, kOffVersion, 2));
  if (version != kFormatV1 && version != kFormatV2) {
    return fail(CoeffErrorCode::unsupported_version,
                "format version " + std::to_string(version) + " at offset 4, expected 1 or 2");
  }
  const std::size_t nb = b[kOffNBias], ns = b[kOffNScale];
  if (nb < 1 || nb > kMaxBiasCoeffs || ns > kMaxScaleCoeffs) {
    return fail(CoeffErrorCode::bad_order, "n_bias " + std::to_string(nb) + " (offset 6), n_scale " +
                                               std::to_string(ns) +
                                               " (offset 7); expected 1..8 and 0..8");
  }
  const auto total_len = get_le(b, kOffTotalLen, 4);
  if (b.size() < total_len) {
    return fail(CoeffErrorCode::truncated, std::to_string(b.size()) + " bytes, header declares " +
                                               std::to_string(total_len));
  }
  if (b.size() > total_len) {
    return fail(CoeffErrorCode::trailing_bytes, std::to_string(b.size()) +
                                                    " bytes, header declares " +
                                                    std::to_string(total_len));
  }
  if (total_len != blob_size_bytes(nb, ns, version)) {
    return fail(CoeffErrorCode::size_field,
                "total_len " + std::to_string(total_len) + " (offset 8), expected " +
                    std::to_string(blob_size_bytes(nb, ns, version)) + " for format " +
                    std::to_string(version) + ", n_bias " + std::to_string(nb) + ", n_scale " +
                    std::to_string(ns));
  }
  const std::size_t crc_off = b.size() - kBlobCrcBytes;
  const auto stored = static_cast<std::uint32_t>(get_le(b, crc_off, 4));
  const auto computed = crc32_ieee(b.first(crc_off));
  if (stored != computed) {
    return fail(CoeffErrorCode::crc_mismatch, "CRC-32 at offset " + std::to_string(crc_off) +
                                                  " is " + hex32(stored) + ", computed " +
                                                  hex32(computed) + " (blob corrupted)");
  }
  if (get_le(b, kOffReserved, 4) != 0) {
    return fail(CoeffErrorCode::reserved_nonzero, "reserved field at offset 12 is not zero");
  }
  CoefficientSet s;
  s.format_version = version;
  struct TextField {
    std::string* dst;
    std::size_t off, size;
    const char* name;
  };
  for (const TextField& f : {TextField{&s.device_serial, kOffSerial, kSerialBytes, "device_serial"},
                             TextField{&s.model, kOffModel, kModelBytes, "model"},
                             TextField{&s.output_unit, kOffUnit, kUnitBytes, "output_unit"},
                             TextField{&s.fit_guid, kOffGuid, kGuidBytes, "fit_guid"}}) {
    auto text = get_text(b, f.off, f.size);
    if (!text) {
      return fail(CoeffErrorCode::bad_string,
                  std::string(f.name) + " at offset " + std::to_string(f.off) +
                      ": expected printable ASCII, NUL-terminated within " +
                      std::to_string(f.size) + " bytes, zero-padded");
    }
    *f.dst = std::move(*text);
  }
  s.fit_id = get_le(b, kOffFitId, 8);
  s.created_unix_s = static_cast<std::int64_t>(get_le(b, kOffCreated, 8));
  s.t_ref_c = get_f64(b, kOffTRef);
  s.cal_min_c = get_f64(b, kOffCalMin);
  s.cal_max_c = get_f64(b, kOffCalMax);
  s.k1_ref = get_f64(b, kOffK1Ref);
  if (version == kFormatV2)
    for (const V2Field& f : kV2Fields) s.*f.member = get_f64(b, f.off);
  const std::size_t coeffs = coeffs_offset(version);
  for (std::size_t k = 0; k < nb; ++k) s.bias_g.push_back(get_f64(b, coeffs + 8 * k));
  for (std::size_t k = 0; k < ns; ++k) s.scale.push_back(get_f64(b, coeffs + 8 * (nb + k)));
  if (auto e = validate(s)) return fail(e->code, e->message);
  return s;
}

}  // namespace ats::reports

// coeff_blob.hpp — the binary coefficient blob firmware loads (format versions 1 and 2).
//
// Layout (little-endian, IEEE-754 binary64 numbers; byte by byte in docs/coefficients.md):
//   0 "ATSC" | 4 u16 version | 6 u8 n_bias | 7 u8 n_scale | 8 u32 total_len | 12 u32 reserved
//   16 serial[32] | 48 model[32] | 80 unit[8] | 88 fit_guid[48] | 136 u64 fit_id
//   144 i64 created_unix_s | 152 f64 T_ref_c | 160 f64 cal_min_c | 168 f64 cal_max_c
//   176 f64 K1_ref | format 2 only: 184 f64 tau_s | 192 f64 h | 200 f64 c | 208 f64 rate_window_s
//   | 216 f64 rate_deadband_c_per_min | then (184 or 224) f64 b_0..b_n | f64 s_1..s_m
//   | u32 CRC-32 of all preceding bytes
// Text fields are printable ASCII, NUL-terminated inside the field and zero-padded.
// The C reference reports/firmware/ats_coeff.{h,c} parses the same bytes.
#pragma once

#include "ats/reports/error.hpp"
#include "ats/reports/coefficient_set.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace ats::reports {

inline constexpr std::uint16_t kBlobFormatVersion = kFormatV2;  ///< newest format written and read
inline constexpr std::size_t kBlobHeaderBytes = 184;  ///< fixed part shared by both formats
inline constexpr std::size_t kBlobV2BlockBytes = 40;  ///< format 2: τ, h, c, window, deadband
inline constexpr std::size_t kBlobCrcBytes = 4;

/// Size in bytes of the blob of a set with n_bias b_k and n_scale s_k (format 1 or 2).
constexpr std::size_t blob_size_bytes(std::size_t n_bias, std::size_t n_scale, std::uint16_t format_version = kFormatV1) {
  return kBlobHeaderBytes + (format_version == kFormatV2 ? kBlobV2BlockBytes : 0) + 8 * (n_bias + n_scale) +
         kBlobCrcBytes;
}

/// CRC-32 (IEEE 802.3 / zlib, reflected 0xEDB88320, init and xorout 0xFFFFFFFF).
std::uint32_t crc32_ieee(std::span<const std::uint8_t> bytes);

/// Encodes `set` as a blob of set.format_version. Fails (unsupported_version / bad_string /
/// bad_order / bad_value, field named) when validate(set) fails; a blob this returns always
/// decodes to an equal set.
[[nodiscard]] CoeffResult<std::vector<std::uint8_t>> encode_blob(const CoefficientSet& set);

/// Decodes and validates a blob: size, magic, version, orders, declared size (truncated /
/// trailing bytes), CRC-32, reserved field, text fields, values — in that order, stopping
/// at the first failure, whose message names the field, its byte offset and what was
/// expected. Never reads outside `bytes`.
[[nodiscard]] CoeffResult<CoefficientSet> decode_blob(std::span<const std::uint8_t> bytes);

}  // namespace ats::reports

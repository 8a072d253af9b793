// coeff_mutations.hpp — ways to damage a valid blob, each with the check that must catch it.
// Shared by the C++ decoder test and the C reference test so both face the same bad input.
#pragma once

#include "ats/reports/coeff_blob.hpp"

#include <bit>
#include <cstring>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace ats::reports::testing {

using Bytes = std::vector<std::uint8_t>;

// Rewrites the trailing CRC so a mutation reaches the check after the CRC.
inline void fix_crc(Bytes& b) {
  const std::size_t off = b.size() - kBlobCrcBytes;
  const std::uint32_t crc = crc32_ieee(std::span(b).first(off));
  for (std::size_t i = 0; i < 4; ++i) b[off + i] = static_cast<std::uint8_t>(crc >> (8 * i));
}

inline void put_f64(Bytes& b, std::size_t off, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  for (std::size_t i = 0; i < 8; ++i) b[off + i] = static_cast<std::uint8_t>(bits >> (8 * i));
}

struct Mutation {
  std::string name;
  std::function<void(Bytes&)> apply;
  CoeffErrorCode expected;
};

inline std::vector<Mutation> blob_mutations() {
  return {
      {"empty", [](Bytes& b) { b.clear(); }, CoeffErrorCode::too_short},
      {"cut_inside_header", [](Bytes& b) { b.resize(100); }, CoeffErrorCode::too_short},
      {"truncated_by_one_byte", [](Bytes& b) { b.pop_back(); }, CoeffErrorCode::truncated},
      {"truncated_to_minimum", [](Bytes& b) { b.resize(blob_size_bytes(1, 0)); },
       CoeffErrorCode::truncated},
      {"trailing_byte", [](Bytes& b) { b.push_back(0); }, CoeffErrorCode::trailing_bytes},
      {"bad_magic", [](Bytes& b) { b[0] = 'X'; }, CoeffErrorCode::bad_magic},
      {"version_3", [](Bytes& b) { b[4] = 3; fix_crc(b); }, CoeffErrorCode::unsupported_version},
      {"format_1_relabelled_2", [](Bytes& b) { b[4] = 2; fix_crc(b); }, CoeffErrorCode::size_field},
      {"version_0", [](Bytes& b) { b[4] = 0; fix_crc(b); }, CoeffErrorCode::unsupported_version},
      {"n_bias_zero", [](Bytes& b) { b[6] = 0; }, CoeffErrorCode::bad_order},
      {"n_scale_nine", [](Bytes& b) { b[7] = 9; }, CoeffErrorCode::bad_order},
      {"total_len_disagrees_with_orders",
       [](Bytes& b) { b[6] = static_cast<std::uint8_t>(b[6] - 1); }, CoeffErrorCode::size_field},
      {"coefficient_bit_flip", [](Bytes& b) { b[kBlobHeaderBytes + 3] ^= 0x10; },
       CoeffErrorCode::crc_mismatch},
      {"serial_byte_changed", [](Bytes& b) { b[16] ^= 0x01; }, CoeffErrorCode::crc_mismatch},
      {"crc_byte_changed", [](Bytes& b) { b.back() ^= 0x80; }, CoeffErrorCode::crc_mismatch},
      {"reserved_nonzero", [](Bytes& b) { b[13] = 1; fix_crc(b); }, CoeffErrorCode::reserved_nonzero},
      {"serial_not_terminated",
       [](Bytes& b) { std::memset(b.data() + 16, 'A', 32); fix_crc(b); }, CoeffErrorCode::bad_string},
      {"serial_empty", [](Bytes& b) { std::memset(b.data() + 16, 0, 32); fix_crc(b); },
       CoeffErrorCode::bad_string},
      {"model_garbage_after_nul", [](Bytes& b) { b[48 + 31] = 'z'; fix_crc(b); },
       CoeffErrorCode::bad_string},
      {"unit_control_character", [](Bytes& b) { b[80] = '\t'; fix_crc(b); }, CoeffErrorCode::bad_string},
      {"t_ref_nan",
       [](Bytes& b) { put_f64(b, 152, std::numeric_limits<double>::quiet_NaN()); fix_crc(b); },
       CoeffErrorCode::bad_value},
      {"k1_ref_negative", [](Bytes& b) { put_f64(b, 176, -1.3); fix_crc(b); }, CoeffErrorCode::bad_value},
      {"cal_range_inverted", [](Bytes& b) { put_f64(b, 160, 80.0); fix_crc(b); }, CoeffErrorCode::bad_value},
      // Issue #14: a blob whose creation date printed as year 23737 was accepted.
      {"created_after_year_9999",
       [](Bytes& b) {
         const std::uint64_t s = 686'900'000'000;  // 23736-10-.., seconds since 1970
         for (std::size_t i = 0; i < 8; ++i) b[144 + i] = static_cast<std::uint8_t>(s >> (8 * i));
         fix_crc(b);
       },
       CoeffErrorCode::bad_value},
      {"created_before_1970", [](Bytes& b) { std::memset(b.data() + 144, 0xFF, 8); fix_crc(b); },  // -1 s
       CoeffErrorCode::bad_value},
      {"bias_infinite",
       [](Bytes& b) { put_f64(b, kBlobHeaderBytes, std::numeric_limits<double>::infinity()); fix_crc(b); },
       CoeffErrorCode::bad_value},
  };
}

}  // namespace ats::reports::testing

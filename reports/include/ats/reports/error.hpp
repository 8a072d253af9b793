// error.hpp — expected failures of the coefficient export/import code, as values.
//
// Fallible coefficient functions return CoeffResult<T> (std::expected<T, CoeffError>: a
// value, or why not). Every way a coefficient set, blob or JSON document can be wrong has
// a code (the same identifiers as the C reference's ats_coeff_status_name(), so a report
// from the firmware and one from the station read alike) and a one-line message naming the
// field and what was expected. Exceptions remain for programmer errors (value() on an error
// throws std::bad_expected_access).
#pragma once

#include <expected>
#include <string>
#include <string_view>

namespace ats::reports {

enum class CoeffErrorCode {
  too_short,            ///< fewer bytes than the smallest valid blob
  bad_magic,            ///< bytes 0..3 are not "ATSC"
  unsupported_version,  ///< blob / set format version is neither 1 nor 2
  bad_order,            ///< too many / too few b_k or s_k
  truncated,            ///< fewer bytes than the blob header declares
  trailing_bytes,       ///< more bytes than the blob header declares
  size_field,           ///< total_len disagrees with the orders
  crc_mismatch,         ///< stored CRC-32 differs from the computed one
  reserved_nonzero,     ///< a reserved field is not zero
  bad_string,           ///< text field too long, empty where required, or not printable ASCII
  bad_value,            ///< non-finite number, K1_ref <= 0, cal_min_c >= cal_max_c
  serial_mismatch,      ///< coefficients are for another device serial number
  bad_input,            ///< compensate(): output or temperature not finite
  scale_not_positive,   ///< compensate(): K1(T) <= 0
  time_not_increasing,  ///< FirmwareCompensator::step(): time earlier than the previous reading
  bad_json,             ///< JSON document malformed, field missing or of the wrong type
};

/// Upper-case identifier, e.g. "CRC_MISMATCH" (matches ats_coeff_status_name()).
std::string_view to_string(CoeffErrorCode code);

struct CoeffError {
  CoeffErrorCode code = CoeffErrorCode::bad_value;
  std::string message;  ///< one line: field / offset and what was expected
};

/// A value, or a CoeffError saying why not.
template <class T>
using CoeffResult = std::expected<T, CoeffError>;

}  // namespace ats::reports

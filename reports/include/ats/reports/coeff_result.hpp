// coeff_result.hpp — expected failures of the coefficient export/import code, as values.
//
// Every way a coefficient set, blob or JSON document can be wrong has a code (the same
// identifiers as the C reference's ats_coeff_status_name(), so a report from the firmware
// and one from the station read alike) and a one-line message naming the field and what
// was expected. value() on an error and error() on a value are programmer errors (throw).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace ats::reports {

enum class CoeffErrorCode {
  too_short,            ///< fewer bytes than the smallest valid blob
  bad_magic,            ///< bytes 0..3 are not "ATSC"
  unsupported_version,  ///< blob format version is not kBlobFormatVersion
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
class [[nodiscard]] CoeffResult {
 public:
  CoeffResult(T v) : value_(std::move(v)) {}          // NOLINT: implicit is the point
  CoeffResult(CoeffError e) : error_(std::move(e)) {}  // NOLINT
  bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const T& value() const {
    if (!value_) throw std::logic_error("CoeffResult::value() on error: " + error_->message);
    return *value_;
  }
  const CoeffError& error() const {
    if (!error_) throw std::logic_error("CoeffResult::error() on a value");
    return *error_;
  }

 private:
  std::optional<T> value_;
  std::optional<CoeffError> error_;
};

}  // namespace ats::reports

// fuzz_blob.cpp — the C++ blob decoder: decode_blob() on any bytes.
//
// Properties: a refusal is one printable line; an accepted blob passes validate(),
// re-encodes to exactly the same bytes (nothing in an accepted blob is ignored), and
// its creation date prints as a four-digit year (ats export --check shows it).
#include "harness.hpp"

#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"

#include <algorithm>
#include <span>
#include <string>

namespace ats::fuzz {

int fuzz_blob(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  const auto set = reports::decode_blob(bytes);
  if (!set) {
    require_one_line(set.error().message, "refusal");
    return 0;
  }
  require(!reports::validate(*set).has_value(), "decoded set does not validate");
  const auto again = reports::encode_blob(*set);
  require(again.has_value(), "decoded set does not encode");
  require(std::equal(again->begin(), again->end(), bytes.begin(), bytes.end()), "re-encoded blob differs");
  const std::string created = reports::format_utc(set->created_unix_s);
  require(created.size() == 20 && reports::parse_utc(created) == set->created_unix_s,
          "creation date prints as \"" + created + "\"");
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_blob)

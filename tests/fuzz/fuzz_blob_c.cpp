// fuzz_blob_c.cpp — the C99 firmware reference: ats_coeff_parse() on any bytes, against C++.
//
// Differential: the firmware's parser (reports/firmware/ats_coeff.c) and the station's
// (decode_blob) must give the same verdict on every input — the same status name, and
// for an accepted blob the same fields, bit for bit. Compensation with an accepted set
// is finite or refused (BAD_INPUT / SCALE_NOT_POSITIVE), never a crash.
#include "harness.hpp"

#include "ats/reports/coeff_blob.hpp"
#include "ats_coeff.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <span>
#include <string>

namespace ats::fuzz {
namespace {

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

}  // namespace

int fuzz_blob_c(const std::uint8_t* data, std::size_t size) {
  ats_coeff_set c{};
  const ats_coeff_status status = ats_coeff_parse(data, size, nullptr, &c);
  const auto cpp = reports::decode_blob(std::span<const std::uint8_t>(data, size));
  const std::string c_name = ats_coeff_status_name(status);
  const std::string cpp_name = cpp ? "OK" : std::string(reports::to_string(cpp.error().code));
  require(c_name == cpp_name, "C reference says " + c_name + ", C++ decoder says " + cpp_name);
  if (status != ATS_COEFF_OK) return 0;

  const reports::CoefficientSet& s = *cpp;
  require(s.device_serial == c.device_serial && s.model == c.model && s.output_unit == c.output_unit &&
              s.fit_guid == c.fit_guid,
          "text fields differ");
  require(s.fit_id == c.fit_id && s.created_unix_s == c.created_unix_s, "integer fields differ");
  require(same_bits(s.t_ref_c, c.t_ref_c) && same_bits(s.cal_min_c, c.cal_min_c) &&
              same_bits(s.cal_max_c, c.cal_max_c) && same_bits(s.k1_ref, c.k1_ref),
          "header numbers differ");
  require(s.bias_g.size() == c.n_bias && s.scale.size() == c.n_scale, "orders differ");
  for (std::size_t k = 0; k < s.bias_g.size(); ++k) require(same_bits(s.bias_g[k], c.bias_g[k]), "b_k differs");
  for (std::size_t k = 0; k < s.scale.size(); ++k) require(same_bits(s.scale[k], c.scale[k]), "s_k differs");

  // Two readings: at T_ref and far outside the calibrated range (clipped, flagged).
  for (const double temp_c : {c.t_ref_c, c.cal_max_c + 1000.0}) {
    ats_comp_result out{};
    const ats_coeff_status st = ats_coeff_compensate(&c, 1.3, temp_c, &out);
    require(st == ATS_COEFF_OK || st == ATS_COEFF_ERR_BAD_INPUT || st == ATS_COEFF_ERR_SCALE_NOT_POSITIVE,
            std::string("compensate: ") + ats_coeff_status_name(st));
    if (st == ATS_COEFF_OK) require(out.temp_used_c >= c.cal_min_c && out.temp_used_c <= c.cal_max_c, "T not clipped");
  }
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_blob_c)

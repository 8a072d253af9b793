// harness.hpp — the fuzz targets of ATS (docs/fuzzing.md).
//
// Each target takes one input (the bytes a file, a device or a unit could hand to
// ATS), runs the parser on it and checks properties every answer must have (an
// accepted CSV's serials are clean text, every plan error has a line and is one
// printable line, an accepted blob re-encodes to the same bytes, ...). A broken
// property throws Violation: under libFuzzer that is a crash with a reproducer, in
// the regression test (fuzz_regression_test.cpp) a failure naming the input.
//
// Built two ways from the same files: with clang and -fsanitize=fuzzer (scripts/fuzz,
// ATS_LIBFUZZER_TARGET defined: the file also defines LLVMFuzzerTestOneInput), and
// with the normal build, where the regression test runs every reproducer in
// tests/fuzz/findings/ and every seed through the same functions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>

namespace ats::fuzz {

/// A property of the parser's answer did not hold for this input.
struct Violation : std::logic_error {
  using std::logic_error::logic_error;
};

/// Throws Violation(what) unless `ok`.
inline void require(bool ok, const std::string& what) {
  if (!ok) throw Violation(what);
}

/// Throws unless `text` is one line of printable UTF-8 (what every message must be).
void require_one_line(std::string_view text, const std::string& what);

int fuzz_csv(const std::uint8_t* data, std::size_t size);           ///< db: check_csv + import of accepted files
int fuzz_plan(const std::uint8_t* data, std::size_t size);          ///< station/plan: load_plan_text
int fuzz_register_map(const std::uint8_t* data, std::size_t size);  ///< thermal: parse_register_map
int fuzz_scpi(const std::uint8_t* data, std::size_t size);          ///< station/instruments: SCPI replies
int fuzz_modbus_reply(const std::uint8_t* data, std::size_t size);  ///< thermal: register words -> reading
int fuzz_blob(const std::uint8_t* data, std::size_t size);          ///< reports: decode_blob (C++)
int fuzz_blob_c(const std::uint8_t* data, std::size_t size);        ///< reports/firmware: ats_coeff_parse (C99)

}  // namespace ats::fuzz

#ifdef ATS_LIBFUZZER_TARGET
#define ATS_FUZZ_ENTRY(fn) \
  extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) { return ::ats::fuzz::fn(data, size); }
#else
#define ATS_FUZZ_ENTRY(fn)
#endif

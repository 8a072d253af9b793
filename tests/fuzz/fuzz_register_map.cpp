// fuzz_register_map.cpp — the register-map reader: parse_register_map() on any bytes.
//
// Properties: a refusal is one printable line naming the file; an accepted map's
// run_value and stop_value fit the run register's encoding (so start() and stop()
// can always be written), every register lies inside the 16-bit address space, and
// the driver's read plan covers every variable in blocks of at most 125 registers.
#include "harness.hpp"

#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/register_map_codec.hpp"

#include <string>

namespace ats::fuzz {

int fuzz_register_map(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto r = thermal::parse_register_map(text, "fuzz.toml");
  if (!r) {
    require(r.error().message.starts_with("fuzz.toml:"), "refusal without the file: " + r.error().message);
    require_one_line(r.error().message, "refusal");
    return 0;
  }
  const thermal::RegisterMap& m = *r;
  require(thermal::encode_raw(m.run.reg, m.run.run_value).has_value(), "accepted a run_value the register cannot hold");
  require(thermal::encode_raw(m.run.reg, m.run.stop_value).has_value(), "accepted a stop_value the register cannot hold");
  std::size_t covered = 0;
  for (const thermal::RegisterSpec* s : m.registers())
    require(s->address >= 0 && s->address + s->word_count() <= 65536, "register " + s->name + " outside 0..65535");
  for (const auto& b : thermal::plan_reads(m)) {
    require(b.count >= 1 && b.count <= 125, "read block of " + std::to_string(b.count) + " registers");
    covered += b.vars.size();
  }
  require(covered == m.registers().size(), "read plan does not cover every variable");
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_register_map)

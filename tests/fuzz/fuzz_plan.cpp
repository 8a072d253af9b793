// fuzz_plan.cpp — the plan reader: load_plan_text() on any bytes.
//
// Properties: a refused plan lists at least one error, each with a line (every
// error of a plan that was read can be found in the file, also for a default whose
// section is absent) and a key and message that are one printable line; an accepted
// plan has clean one-line names, every scanner setting the driver accepts, and its
// JSON (what `ats plan validate --json` prints) serialises strictly.
#include "harness.hpp"

#include "ats/input/text.hpp"
#include "ats/station/instruments/instrument_settings.hpp"
#include "ats/station/plan/plan.hpp"
#include "ats/station/plan/plan_json.hpp"

#include <filesystem>
#include <string>

namespace ats::fuzz {

int fuzz_plan(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  station::PlanLoadOptions options;
  options.register_map_dir = std::filesystem::path(ATS_SOURCE_DIR) / "thermal" / "register-maps";
  const auto r = station::load_plan_text(text, "fuzz.toml", options);
  if (!r.ok()) {
    require(!r.errors.empty(), "refused without an error");
    for (const auto& e : r.errors) {
      require(e.line >= 1, "error without a line: " + station::format_plan_error(e));
      require_one_line(e.key, "error key");
      require_one_line(e.message, "error message");
    }
    return 0;
  }
  const station::Plan& p = *r.plan;
  require(!input::one_line_problem(p.station_id) && !input::one_line_problem(p.operator_name), "accepted names");
  for (const auto& d : p.devices)
    require(!input::one_line_problem(d.serial) && !input::one_line_problem(d.lot) &&
                !input::one_line_problem(d.model),
            "accepted device text \"" + input::printable(d.serial) + "\"");
  require(station::scanner_nplc_allowed(p.scanner.nplc), "accepted nplc the scanner refuses");
  require(station::serial_baud_supported(p.scanner.baud), "accepted a baud rate the serial driver refuses");
  for (int ch : p.scanner.channels) require(station::scanner_channel_exists(ch), "accepted a channel that does not exist");
  // Strict dump: throws nlohmann::json::type_error on a string that is not UTF-8.
  (void)station::plan_to_json(p).dump();
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_plan)

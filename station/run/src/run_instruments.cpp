// run_instruments.cpp — the run's instruments, matched and recorded (run_instruments.hpp).
#include "ats/station/run/run_instruments.hpp"

#include <nlohmann/json.hpp>

namespace ats::station {
namespace {

std::string provides_json(const StationInstrument& inst) {
  return nlohmann::json{{"channels", inst.channels}, {"sensors", inst.sensors}}.dump();
}

}  // namespace

std::string current_identity(const StationLinks& links, const std::string& role) {
  if (role == "scanner")
    if (const auto* s = dynamic_cast<const ScpiScanner*>(links.scanner.get())) return s->identity();
  if (role == "positioner")
    if (const auto* p = dynamic_cast<const ScpiPositioner*>(links.positioner.get())) return p->identity();
  if (role == "chamber" && links.chamber) return links.chamber->identity();
  return "";
}

std::vector<InstrumentIdentity> link_identities(const StationLinks& links) {
  std::vector<InstrumentIdentity> out;
  if (links.chamber) out.push_back({"chamber", links.chamber->endpoint(), links.chamber->identity()});
  if (links.scanner) out.push_back({"scanner", links.scanner->endpoint(), current_identity(links, "scanner")});
  if (links.positioner)
    out.push_back({"positioner", links.positioner->endpoint(), current_identity(links, "positioner")});
  return out;
}

InstrumentCheck check_instruments(const std::vector<InstrumentIdentity>& identities, const StationFile* file,
                                  std::chrono::year_month_day today, bool allow_expired) {
  InstrumentCheck check;
  for (const auto& id : identities) {
    db::RunInstrument row;
    row.role = id.role;
    row.endpoint = id.endpoint;
    row.identity = id.identity;
    const std::string serial = identity_serial(id.identity);
    if (!serial.empty()) row.serial = serial;
    if (file != nullptr) {
      const InstrumentMatch m = match_instrument(*file, id.role, serial);
      if (!m.note.empty()) check.notes.push_back(m.note);
      if (m.instrument == nullptr && m.note.empty())
        check.notes.push_back("the " + id.role + " at " + id.endpoint + " is not in the station file " +
                              file->path.string() + ": its calibration is not checked");
      if (const StationInstrument* inst = m.instrument) {
        row.matched_by = m.matched_by;
        row.asset = inst->asset;
        if (!inst->serial.empty()) row.asset_serial = inst->serial;
        row.calibration_due = date_text(inst->calibration_due);
        row.provides_json = provides_json(*inst);
        const bool expired = calibration_state(*inst, today) == CalibrationState::expired;
        row.calibration = expired ? "expired" : "ok";
        if (expired) {
          row.expired_allowed = allow_expired;
          check.expired.push_back("the " + id.role + " asset " + inst->asset +
                                  (inst->serial.empty() ? "" : " (serial " + inst->serial + ")") + " at " + id.endpoint +
                                  ": calibration due " + *row.calibration_due + ", " +
                                  describe_calibration(*inst, today));
        }
      }
    }
    check.rows.push_back(std::move(row));
  }
  check.allowed = allow_expired;
  return check;
}

thermal::Status record_run_instruments(db::Database& db, db::RowId run_id, double time_s, const InstrumentCheck& check) {
  for (db::RunInstrument row : check.rows) {
    row.run_id = run_id;
    row.time_s = time_s;
    if (auto id = db::add_run_instrument(db, row); !id) return thermal::fatal(id.error().message);
  }
  return {};
}

}  // namespace ats::station

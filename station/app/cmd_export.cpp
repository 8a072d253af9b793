// cmd_export.cpp — coefficient sets for firmware, from the fits in the database.
//
//   ats export --device SN [--fit ID] --format json|c|bin [--blob-version 1|2] [--force]
//              [-o FILE|-] [--by NAME] [--db FILE]
//       builds the set from the device's current fit (StoreReader::current_fit: pinned, else the newest
//       full-range complete fit; or fit ID, which must be that device's; an incomplete fit
//       only with --force), in blob format 2 when the fit found τ, h or c (else 1, or as
//       --blob-version says), writes it atomically (temporary file + rename; nothing on any
//       error; default out/export/<SN>-fit<ID>.<json|h|bin>; "-" = stdout) and records the
//       export in coefficient_sets (fit, blob bytes, format, CRC-32, path, who, when) in the
//       same step. The same fit always gives the same bytes (created = the fit's time).
//   ats export --list --device SN [--json] [--db FILE]      what was exported when, by whom, CRC
//   ats export --check FILE [--serial SN] [--json] [--db FILE]
//       decodes a blob (e.g. read back from a unit) and prints it, or the reason it is rejected;
//       names the recorded export it is, when the database has it.
// --db FILE or --db postgresql://… (the central store: any unit, wherever it was tested;
// docs/central-store.md). User documentation: docs/coefficients.md ("Exporting from the database").
// Exit codes: 0 ok; 1 bad input (unknown device, no fit, fit of another device, fit with an
// undetermined term or no scale factor, blob rejected); 2 usage; 3 database or file failure.
#include "cli_common.hpp"
#include "command_registry.hpp"
#include "text_argument.hpp"
#include "json_output.hpp"

#include "ats/db/central/store_reader.hpp"
#include "ats/db/database.hpp"
#include "ats/db/store_reader.hpp"
#include "ats/input/file.hpp"
#include "ats/input/number_text.hpp"
#include "ats/reports/coeff_blob.hpp"
#include "ats/reports/coeff_export.hpp"
#include "ats/reports/coeff_from_fit.hpp"
#include "ats/station/jobs/fit_lineage.hpp"

#include <nlohmann/json.hpp>
#include <unistd.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <sstream>

namespace {

namespace fs = std::filesystem;
using namespace ats;
using app::kExitBadInput;
using app::kExitOk;
using app::kExitRuntime;
using app::kExitUsage;

struct ExportArgs {
  std::string device, format, output, by, db, check, serial;
  db::RowId fit_id = 0;
  int blob_version = 0;  ///< 0: from the fit
  bool fit_given = false, list = false, json = false, force = false;
};

int fail(int code, const std::string& message) {
  std::cerr << "ats export: " << message << "\n";
  return code;
}

std::string db_name(const ExportArgs& a) {
  return db::central::is_central_url(a.db) ? db::central::redacted_url(a.db)
                                           : (a.db.empty() ? db::default_database_path() : fs::path(a.db)).string();
}

std::string hex32(std::uint32_t v) {
  char buf[11];
  std::snprintf(buf, sizeof buf, "0x%08X", static_cast<unsigned>(v));
  return buf;
}

std::string num(double v) { return nlohmann::json(v).dump(); }  // shortest round-trip form

/// A serial number as a file-name part: anything but [A-Za-z0-9._-] becomes '_'.
std::string file_safe(std::string s) {
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-')) c = '_';
  return s;
}

/// Opens an existing store — a station's file or the central store (--db postgresql://…);
/// a missing file is bad input (nothing to export from).
db::Result<std::unique_ptr<db::StoreReader>> open_existing(const ExportArgs& a, bool read_only) {
  return db::central::open_store_reader(a.db, read_only);
}

int db_fail(const db::Error& e) { return fail(app::exit_code_for(e), e.message); }

// ---- ats export --device SN --format F --------------------------------------------------

std::string fmt3(double v) { return input::number_text("%.3g", v); }

/// "firmware residual of this blob (format 2: K0, K1, h) 6.1 µg rms, 21 µg max over the fit's
/// runs (format 1 would give 18.8 µg rms)", from the fit's stored firmware_residual.
std::string firmware_line(const nlohmann::json& doc, std::uint16_t format_version) {
  const auto fw = doc.is_object() && doc.contains("firmware_residual") ? doc["firmware_residual"] : nlohmann::json();
  if (!fw.is_object() || !fw.value("available", false))
    return "firmware residual: not stored with this fit (fit it again with this ATS to see it)";
  const std::string mine = format_version == reports::kFormatV2 ? "v2" : "v1";
  if (!fw.contains(mine)) return "firmware residual: not stored for blob format " + std::to_string(format_version);
  const auto& r = fw[mine];
  std::string terms;
  for (const auto& t : r.value("terms", nlohmann::json::array())) terms += (terms.empty() ? "" : ", ") + t.get<std::string>();
  std::string s = "firmware residual of this blob (format " + std::to_string(format_version) + ": " + terms + ") " +
                  fmt3(r.value("rms_ug", NAN)) + " µg rms, " + fmt3(r.value("max_abs_ug", NAN)) +
                  " µg max over the fit's runs";
  const std::string other = mine == "v2" ? "v1" : "v2";
  if (fw.contains(other))
    s += " (format " + std::string(other == "v2" ? "2" : "1") + " would give " + fmt3(fw[other].value("rms_ug", NAN)) +
         " µg rms" + (other == "v2" ? "; [acceptance] judged format 2" : "") + ")";
  return s;
}

/// Writes `bytes` to a temporary file beside `final_path` (flushed and fsync'ed); "" on failure.
fs::path write_temp(const fs::path& final_path, const std::string& bytes, std::string& why) {
  std::error_code ec;
  if (!final_path.parent_path().empty()) fs::create_directories(final_path.parent_path(), ec);
  if (ec) {
    why = final_path.parent_path().string() + ": cannot create directory: " + ec.message();
    return {};
  }
  const fs::path tmp = final_path.parent_path() /
                       ("." + final_path.filename().string() + ".tmp-" + std::to_string(getpid()));
  FILE* f = std::fopen(tmp.c_str(), "wb");
  bool ok = f != nullptr && std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
            std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  if (f != nullptr && std::fclose(f) != 0) ok = false;
  if (!ok) {
    why = tmp.string() + ": cannot write";
    fs::remove(tmp, ec);
    return {};
  }
  return tmp;
}

int run_export(const ExportArgs& a) {
  if (a.device.empty()) return fail(kExitUsage, "--device SN is required (or --check FILE)");
  if (a.format.empty()) return fail(kExitUsage, "--format json|c|bin is required");
  auto opened = open_existing(a, false);
  if (!opened) return db_fail(opened.error());
  db::StoreReader& store = *opened.value();
  const std::string file = store.name();

  auto dev = store.find_device(a.device);
  if (!dev) return dev.error().code == db::ErrorCode::not_found ? fail(kExitBadInput, dev.error().message + "; nothing written")
                                                               : db_fail(dev.error());
  auto fits = store.fits_for_device(dev.value().id);
  if (!fits) return db_fail(fits.error());
  auto current = store.current_fit(dev.value().id);
  if (!current) return db_fail(current.error());
  db::FitRecord fit;
  if (a.fit_given) {
    auto f = store.find_fit(a.fit_id);
    if (!f) return fail(app::exit_code_for(f.error()), f.error().message + "; nothing written");
    if (f.value().device_id && *f.value().device_id != dev.value().id) {
      auto owner = store.find_device_by_id(*f.value().device_id);
      return fail(kExitBadInput, "fit " + std::to_string(a.fit_id) + " belongs to device " +
                                     (owner ? owner.value().serial : "id " + std::to_string(*f.value().device_id)) +
                                     ", not " + a.device + "; nothing written");
    }
    fit = f.value();
  } else if (fits.value().empty()) {
    return fail(kExitBadInput, "device " + a.device + " has no fit in " + file + " (fit it first: ats fit)" +
                                   "; nothing written");
  } else if (!current.value()) {
    return fail(kExitBadInput, "device " + a.device + " has only incomplete fits (of runs neither completed nor "
                                   "imported); give one with --fit ID --force, or fit a completed run; nothing written");
  } else {
    fit = current.value()->fit;
  }
  if (fit.incomplete && !a.force)
    return fail(kExitBadInput, "fit " + std::to_string(fit.id) + " (" + a.device +
                                   ") is incomplete: a run it used was neither completed nor imported when fitted "
                                   "(--allow-incomplete); --force to export it anyway; nothing written");

  std::optional<std::uint16_t> version;
  if (a.blob_version != 0) version = static_cast<std::uint16_t>(a.blob_version);
  const auto set = reports::coefficient_set_from_fit_record(fit, dev.value(), version);
  if (!set) return fail(kExitBadInput, set.error().message + "; nothing written");
  const auto blob = reports::encode_blob(set.value());
  if (!blob) return fail(kExitBadInput, "fit " + std::to_string(fit.id) + ": " + blob.error().message);
  const std::vector<std::uint8_t>& bin = blob.value();
  const std::uint32_t crc = reports::crc32_ieee(std::span(bin).first(bin.size() - reports::kBlobCrcBytes));

  std::string content, ext;
  if (a.format == "bin") {
    content.assign(bin.begin(), bin.end());
    ext = "bin";
  } else if (a.format == "c") {
    auto h = reports::to_c_header(set.value());
    if (!h) return fail(kExitBadInput, "fit " + std::to_string(fit.id) + ": " + h.error().message);
    content = h.value();
    ext = "h";
  } else {
    content = ats::app::json_text(reports::to_json(set.value())) + "\n";
    ext = "json";
  }

  const bool to_stdout = a.output == "-";
  // -o names a file; a folder (ending in '/' or existing) gets the default file name in it.
  const std::string default_name = file_safe(a.device) + "-fit" + std::to_string(fit.id) + "." + ext;
  const bool to_folder = !a.output.empty() && !to_stdout &&
                         (a.output.back() == '/' || fs::is_directory(fs::path(a.output)));
  fs::path out = a.output.empty() ? fs::path("out") / "export" / default_name
                 : to_folder      ? fs::path(a.output) / default_name
                                  : fs::path(a.output);
  std::error_code ec;
  if (!to_stdout) out = fs::absolute(out, ec);
  if (!to_stdout && !a.output.empty())  // a folder the user named must exist; only out/export/ is created
    if (auto why = app::check_output_folder(out)) return fail(kExitBadInput, "-o " + *why + "; nothing written");

  db::NewCoefficientSet row;
  row.fit_id = fit.id;
  row.device_id = dev.value().id;
  row.format = "ats-coef-v" + std::to_string(set.value().format_version) + "-" + a.format;
  row.blob.assign(bin.begin(), bin.end());
  row.exported_by = ats::app::person_or_login(a.by);
  row.crc32 = crc;
  row.output_path = to_stdout ? "" : out.string();

  // The file and its record appear together: temp file, row inside a transaction, rename, commit.
  fs::path tmp;
  if (!to_stdout) {
    std::string why;
    tmp = write_temp(out, content, why);
    if (tmp.empty()) return fail(kExitRuntime, why + "; nothing written");
  }
  auto discard = [&](const std::string& why) {
    store.rollback();
    if (!tmp.empty()) fs::remove(tmp, ec);
    return fail(kExitRuntime, why + "; nothing written or recorded");
  };
  if (auto st = store.begin(); !st) return discard(st.error().message);
  auto id = store.insert_coefficient_set(row);
  if (!id) return discard(id.error().message);
  if (to_stdout) {
    std::cout.write(content.data(), static_cast<std::streamsize>(content.size()));
    std::cout.flush();
    if (!std::cout) return discard("cannot write to stdout");
  } else {
    fs::rename(tmp, out, ec);
    if (ec) return discard(out.string() + ": cannot rename " + tmp.string() + ": " + ec.message());
  }
  if (auto st = store.commit(); !st) {
    store.rollback();
    if (!to_stdout) fs::remove(out, ec);
    return fail(kExitRuntime, st.error().message + "; export not recorded, " +
                                  (to_stdout ? std::string("output already on stdout is void") : out.string() + " removed"));
  }

  const reports::CoefficientSet& s = set.value();
  std::ostream& info = to_stdout ? std::cerr : std::cout;
  std::string dynamic;
  for (const auto& t : reports::compensated_terms(s))
    if (t != "K0" && t != "K1") dynamic += ", " + t;
  info << "ats export: " << a.device << " fit " << fit.id << " (" << s.bias_g.size() << " b_k, K1_ref, "
       << s.scale.size() << " s_k" << dynamic << "; T_ref " << num(s.t_ref_c) << " °C, calibrated "
       << num(s.cal_min_c) << " .. " << num(s.cal_max_c) << " °C) -> "
       << (to_stdout ? std::string("stdout") : out.string()) << " (" << a.format << ", " << content.size()
       << " bytes; blob format " << s.format_version << ", CRC-32 " << hex32(crc) << "), recorded as coefficient set "
       << id.value() << " by " << row.exported_by << "\n";
  const auto doc = nlohmann::json::parse(fit.result_json, nullptr, false);
  info << "ats export: " << firmware_line(doc, s.format_version) << "\n";
  if (current.value() && current.value()->fit.id != fit.id)
    info << "ats export: fit " << fit.id << " is not the device's current fit ("
         << station::describe_current_fit(*current.value()) << ")\n";
  const auto skipped = reports::not_exported_terms(doc, s.format_version);
  if (!skipped.empty()) {
    info << "ats export: not compensated by firmware:";
    for (std::size_t i = 0; i < skipped.size(); ++i) info << (i ? "; " : " ") << skipped[i];
    info << "\n";
  }
  return kExitOk;
}

// ---- ats export --list --device SN -----------------------------------------------------

int run_list(const ExportArgs& a) {
  if (a.device.empty()) return fail(kExitUsage, "--list needs --device SN");
  auto opened = open_existing(a, true);
  if (!opened) return db_fail(opened.error());
  auto dev = opened.value()->find_device(a.device);
  if (!dev) return db_fail(dev.error());
  auto sets = opened.value()->coefficient_sets_for_device(dev.value().id);
  if (!sets) return db_fail(sets.error());
  nlohmann::json out = nlohmann::json::array();
  for (const auto& c : sets.value()) {
    out.push_back({{"coefficient_set_id", c.id}, {"exported_at", c.exported_at_utc}, {"exported_by", c.exported_by},
                   {"fit_id", c.fit_id}, {"format", c.format}, {"blob_bytes", c.blob.size()},
                   {"crc32", c.crc32 ? nlohmann::json(hex32(*c.crc32)) : nlohmann::json(nullptr)},
                   {"output_path", c.output_path}});
  }
  if (a.json) {
    std::cout << ats::app::json_text(nlohmann::json{{"device_serial", a.device}, {"exports", out}}) << "\n";
    return kExitOk;
  }
  if (out.empty()) {
    std::cout << a.device << ": no coefficient set exported yet\n";
    return kExitOk;
  }
  std::cout << a.device << ": " << out.size() << " export(s), oldest first; the unit carries the one last loaded\n";
  std::printf("%-5s %-24s %-12s %-6s %-17s %-6s %-10s %s\n", "id", "exported_at (UTC)", "by", "fit", "format",
              "bytes", "crc32", "output");
  for (const auto& r : out) {
    std::printf("%-5lld %-24s %-12s %-6lld %-17s %-6zu %-10s %s\n", static_cast<long long>(r["coefficient_set_id"]),
                r["exported_at"].get<std::string>().c_str(), r["exported_by"].get<std::string>().c_str(),
                static_cast<long long>(r["fit_id"]), r["format"].get<std::string>().c_str(),
                r["blob_bytes"].get<std::size_t>(), r["crc32"].is_null() ? "-" : r["crc32"].get<std::string>().c_str(),
                r["output_path"].get<std::string>().empty() ? "(stdout)" : r["output_path"].get<std::string>().c_str());
  }
  return kExitOk;
}

// ---- ats export --check FILE -------------------------------------------------------------

/// Recorded exports whose blob is exactly `bytes`; nullopt when the database cannot be read.
std::optional<nlohmann::json> recorded_exports(const ExportArgs& a, const std::vector<std::uint8_t>& bytes) {
  nlohmann::json out = nlohmann::json::array();
  auto opened = open_existing(a, true);
  if (!opened) return std::nullopt;
  auto found = opened.value()->exports_with_blob(bytes);
  if (!found) return std::nullopt;
  for (const auto& r : found.value())
    out.push_back({{"coefficient_set_id", r.coefficient_set_id}, {"device_serial", r.device_serial},
                   {"fit_id", r.fit_id}, {"exported_at", r.exported_at_utc}, {"exported_by", r.exported_by},
                   {"output_path", r.output_path}});
  return out;
}

int run_check(const ExportArgs& a) {
  // A blob is at most a few hundred bytes: the 1 MiB limit keeps /dev/zero from being read forever.
  const auto file = input::read_regular_file(a.check, input::kMaxConfigFileBytes);
  if (!file) {
    if (a.json)
      std::cout << ats::app::json_text(nlohmann::json{{"file", a.check}, {"valid", false}, {"reason", "UNREADABLE"},
                                                      {"message", file.error().message}})
                << "\n";
    return fail(kExitBadInput, a.check + ": cannot read the blob: " + file.error().message);
  }
  const std::vector<std::uint8_t> bytes(file->begin(), file->end());
  auto decoded = reports::decode_blob(bytes);
  std::optional<reports::CoeffError> rejected;
  if (!decoded) rejected = decoded.error();
  else if (!a.serial.empty() && decoded.value().device_serial != a.serial)
    rejected = reports::CoeffError{reports::CoeffErrorCode::serial_mismatch,
                                   "device_serial at offset 16 is \"" + decoded.value().device_serial +
                                       "\", expected \"" + a.serial + "\""};
  if (rejected) {
    const std::string name(reports::to_string(rejected->code));
    if (a.json)
      std::cout << ats::app::json_text(nlohmann::json{{"file", a.check}, {"valid", false}, {"reason", name}, {"message", rejected->message}})
                << "\n";
    return fail(kExitBadInput, a.check + ": blob rejected: " + name + ": " + rejected->message);
  }
  const reports::CoefficientSet& s = decoded.value();
  const std::uint32_t crc = reports::crc32_ieee(std::span(bytes).first(bytes.size() - reports::kBlobCrcBytes));
  const auto recorded = recorded_exports(a, bytes);
  if (a.json) {
    std::cout << ats::app::json_text(nlohmann::json{{"file", a.check}, {"valid", true}, {"bytes", bytes.size()}, {"crc32", hex32(crc)},
                                {"set", reports::to_json(s)},
                                {"recorded", recorded ? *recorded : nlohmann::json(nullptr)}})
              << "\n";
    return kExitOk;
  }
  std::cout << a.check << ": valid coefficient blob, format version " << s.format_version << ", "
            << bytes.size() << " bytes, CRC-32 " << hex32(crc) << "\n"
            << "  device_serial  " << s.device_serial << "\n"
            << "  model          " << s.model << "\n"
            << "  fit            " << s.fit_id << " (" << s.fit_guid << ")\n"
            << "  created        " << reports::format_utc(s.created_unix_s) << "\n"
            << "  T_ref          " << num(s.t_ref_c) << " °C\n"
            << "  calibrated     " << num(s.cal_min_c) << " .. " << num(s.cal_max_c) << " °C\n"
            << "  K1_ref         " << num(s.k1_ref) << " " << s.output_unit << "/g\n";
  for (std::size_t k = 0; k < s.bias_g.size(); ++k)
    std::cout << "  b" << k << "             " << num(s.bias_g[k]) << " g" << (k ? "/degC^" + std::to_string(k) : "")
              << "\n";
  for (std::size_t k = 0; k < s.scale.size(); ++k)
    std::cout << "  s" << k + 1 << "             " << num(s.scale[k]) << " 1/degC^" << k + 1 << "\n";
  if (s.format_version == reports::kFormatV2)
    std::cout << "  tau            " << num(s.tau_s) << " s\n"
              << "  h              " << num(s.hysteresis_g) << " g\n"
              << "  c              " << num(s.rate_coeff_g_per_c_per_min) << " g/(degC/min)\n"
              << "  rate window    " << num(s.rate_window_s) << " s, deadband " << num(s.rate_deadband_c_per_min)
              << " degC/min\n";
  if (!recorded)
    std::cout << "  recorded       not looked up (cannot read " << db_name(a) << ")\n";
  else if (recorded->empty())
    std::cout << "  recorded       no export with these exact bytes in " << db_name(a) << "\n";
  for (const auto& r : recorded ? *recorded : nlohmann::json::array())
    std::cout << "  recorded       coefficient set " << r["coefficient_set_id"] << " of "
              << r["device_serial"].get<std::string>() << ", exported " << r["exported_at"].get<std::string>()
              << " by " << r["exported_by"].get<std::string>() << "\n";
  return kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("export", 60, [](CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* sub = app.add_subcommand("export", "Export a device's fitted coefficients for firmware (JSON, C header, "
                                           "blob), list exports, or check a blob");
  auto* device = sub->add_option("--device", a->device, "device serial number")->check(ats::app::text_argument());
  auto* fit = sub->add_option("--fit", a->fit_id,
                              "fit id (default: the device's current fit, see `ats fit --pin`); must be that device's")
                  ->check(app::row_id("fit"));
  auto* blob_version = sub->add_option("--blob-version", a->blob_version,
                                       "blob format: 2 carries the lag and hysteresis, 1 only K0 and K1 "
                                       "(default: 2 when the fit found tau, h or c, else 1)")
                           ->check(CLI::IsMember({1, 2}));
  auto* force = sub->add_flag("--force", a->force, "export an incomplete fit (of a run neither completed nor imported)");
  auto* format = sub->add_option("--format", a->format, "json (tools), c (C99 header), bin (blob for the loader)")
                     ->check(CLI::IsMember({"json", "c", "bin"}));
  auto* output = sub->add_option("-o,--output", a->output,
                                 "file to write, or a folder (ending in /) for the default name "
                                 "(default out/export/<SN>-fit<ID>.<json|h|bin>; - = stdout)");
  auto* by = sub->add_option("--by", a->by, "who exports (default: the login name)")->check(ats::app::text_argument());
  auto* list = sub->add_flag("--list", a->list, "list the device's recorded exports (with --device)");
  auto* check = sub->add_option("--check", a->check, "decode and check a blob file; exit 1 with the reason if bad");
  auto* serial = sub->add_option("--serial", a->serial, "with --check: the serial the blob must carry")
      ->check(ats::app::text_argument());
  sub->add_flag("--json", a->json, "with --list / --check: print JSON");
  sub->add_option("--db", a->db, "database file (default: $ATS_DB, else out/ats.db), or the central store "
                                 "postgresql://… (the login needs the exporter role to record an export)");
  for (CLI::Option* o : {device, fit, format, output, by, list, blob_version, force}) check->excludes(o);
  for (CLI::Option* o : {fit, format, output, by, blob_version, force}) list->excludes(o);
  serial->needs(check);
  ats::app::set_run(sub, [a, fit] {
    a->fit_given = fit->count() > 0;
    if (!a->check.empty()) return run_check(*a);
    if (a->list) return run_list(*a);
    return run_export(*a);
  });
});

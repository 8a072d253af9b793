// cmd_report.cpp — `ats report`: one self-contained, offline HTML file.
//
//   ats report --run ID     [-o FILE] [--db FILE]   run report (reports/run_report.hpp)
//   ats report --device SN  [-o FILE] [--db FILE]   device history (reports/device_report.hpp)
//
// Exactly one of --run / --device. FILE defaults to out/reports/run-<ID>.html or
// out/reports/device-<SN>.html (relative to the current directory; directories are
// created). The page is written to FILE.tmp-<pid> and renamed onto FILE, so FILE is
// either the previous version or the complete new one, never half-written.
// The database is opened read-only; --device also reads the central store (--db
// postgresql://…, docs/central-store.md). Exit codes: 0 written; 1 unknown run/device, missing
// or unreadable database; 2 usage; 3 the file could not be written.
// User documentation: docs/reports.md.
#include "command_registry.hpp"
#include "text_argument.hpp"

#include "ats/db/central/store_reader.hpp"
#include "ats/db/database.hpp"
#include "ats/reports/device_report.hpp"
#include "ats/reports/run_report.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

namespace {

namespace fs = std::filesystem;

struct ReportArgs {
  std::optional<std::int64_t> run_id;
  std::string serial;
  std::string output;
  std::string db_path;
};

/// Serial numbers may hold characters that are awkward in file names: keep [A-Za-z0-9._-].
std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-';
    out += ok ? c : '_';
  }
  return out.empty() ? "device" : out;
}

/// Write `text` to `path` through a temporary file in the same directory and a rename.
bool write_atomically(const fs::path& path, const std::string& text, std::string& error) {
  std::error_code ec;
  if (path.has_parent_path()) {
    fs::create_directories(path.parent_path(), ec);
    if (ec) {
      error = path.parent_path().string() + ": cannot create directory: " + ec.message();
      return false;
    }
  }
  const fs::path tmp = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) {
      error = tmp.string() + ": cannot open for writing";
      return false;
    }
    f.write(text.data(), static_cast<std::streamsize>(text.size()));
    f.flush();
    if (!f) {
      error = tmp.string() + ": write failed (disk full?)";
      f.close();
      fs::remove(tmp, ec);
      return false;
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    error = path.string() + ": cannot rename " + tmp.string() + " onto it: " + ec.message();
    fs::remove(tmp, ec);
    return false;
  }
  return true;
}

int run_report(const ReportArgs& a) {
  std::string html, what;
  fs::path out;
  if (a.run_id) {
    if (ats::db::central::is_central_url(a.db_path)) {
      std::cerr << "ats report: --run reads a station's store (--db FILE): the run's samples stay on the station; "
                   "the central store serves --device\n";
      return ats::app::kExitUsage;
    }
    const fs::path db_path = a.db_path.empty() ? ats::db::default_database_path() : fs::path(a.db_path);
    if (!fs::exists(db_path)) {
      std::cerr << "ats report: " << db_path.string() << ": no such database file (give --db FILE or set ATS_DB)\n";
      return ats::app::kExitBadInput;
    }
    ats::db::OpenOptions ro;
    ro.read_only = true;
    auto db = ats::db::Database::open(db_path, ro);
    if (!db) {
      std::cerr << "ats report: " << db.error().message << "\n";
      return ats::app::kExitBadInput;
    }
    auto r = ats::reports::build_run_report(db.value(), *a.run_id);
    if (!r) {
      std::cerr << "ats report: --run " << *a.run_id << ": " << r.error().message << "\n";
      return r.error().code == ats::db::ErrorCode::not_found ? ats::app::kExitBadInput : ats::app::kExitRuntime;
    }
    html = std::move(r.value().html);
    what = "run " + std::to_string(*a.run_id) + " (" + r.value().run_guid + "): " +
           std::to_string(r.value().devices) + " device(s), " + std::to_string(r.value().devices_with_fit) +
           " with a fit, " + std::to_string(r.value().charts) + " chart(s)";
    out = a.output.empty() ? fs::path("out/reports") / ("run-" + std::to_string(*a.run_id) + ".html") : fs::path(a.output);
  } else {
    // The device's history from either store: a station's file or the central store.
    auto store = ats::db::central::open_store_reader(a.db_path, true);
    if (!store) {
      std::cerr << "ats report: " << store.error().message << "\n";
      return store.error().code == ats::db::ErrorCode::io && ats::db::central::is_central_url(a.db_path)
                 ? ats::app::kExitRuntime
                 : ats::app::kExitBadInput;
    }
    auto r = ats::reports::build_device_report(*store.value(), a.serial);
    if (!r) {
      std::cerr << "ats report: --device " << a.serial << ": " << r.error().message << "\n";
      return r.error().code == ats::db::ErrorCode::not_found ? ats::app::kExitBadInput : ats::app::kExitRuntime;
    }
    html = std::move(r.value().html);
    what = "device " + a.serial + ": " + std::to_string(r.value().runs) + " run(s), " +
           std::to_string(r.value().parameters) + " parameter(s), " + std::to_string(r.value().charts) + " chart(s)";
    out = a.output.empty() ? fs::path("out/reports") / ("device-" + file_safe(a.serial) + ".html") : fs::path(a.output);
  }
  std::string error;
  if (!write_atomically(out, html, error)) {
    std::cerr << "ats report: " << error << "\n";
    return ats::app::kExitRuntime;
  }
  std::cout << "report: " << out.string() << "\n" << what << ", " << html.size() / 1024 << " KiB\n";
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("report", 70, [](CLI::App& app) {
  auto args = std::make_shared<ReportArgs>();
  auto* sub = app.add_subcommand("report", "Write an offline HTML report of a run or of a device's history");
  auto* run = sub->add_option("--run", args->run_id, "Run id (runs.id): profile, outputs vs temperature, fit, "
                                                     "residuals, verdict, events");
  auto* dev = sub->add_option("--device", args->serial, "Device serial: runs, parameter history, repeatability, "
                                                         "coefficients, exports")->check(ats::app::text_argument());
  run->excludes(dev);
  dev->excludes(run);
  sub->add_option("-o,--output", args->output,
                  "HTML file to write (default out/reports/run-<ID>.html or out/reports/device-<SN>.html)");
  sub->add_option("--db", args->db_path, "Database file (default $ATS_DB, else out/ats.db); with --device also "
                                          "the central store, postgresql://…");
  sub->callback([sub, run, dev] {
    if (run->count() == 0 && dev->count() == 0) throw CLI::RequiredError("--run ID or --device SN");
    (void)sub;
  });
  ats::app::set_run(sub, [args] { return run_report(*args); });
});

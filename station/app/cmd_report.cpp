// cmd_report.cpp — `ats report`: one self-contained, offline HTML file.
//
//   ats report --run ID     [-o FILE] [--db FILE]   run report (reports/run_report.hpp)
//   ats report --device SN  [-o FILE] [--db FILE]   device history (reports/device_report.hpp)
//
// Exactly one of --run / --device. FILE defaults to out/reports/run-<ID>.html or
// out/reports/device-<SN>.html (relative to the current directory; that default folder is
// created); a FILE given with -o must be in an existing folder. The page is written to
// FILE.tmp-<pid> and renamed onto FILE, so FILE is either the previous version or the
// complete new one, never half-written. The database is opened read-only; --device also
// reads the central store (--db postgresql://…, docs/central-store.md). Exit codes:
// 0 written; 1 unknown run/device (with "did you mean"), missing database file, -o into a
// missing folder; 2 usage; 3 the store could not be read, or the file could not be written.
// User documentation: docs/reports.md.
#include "cli_common.hpp"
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
  using ats::app::fail;
  if (!a.output.empty())
    if (auto why = ats::app::check_output_folder(a.output)) return fail("report", ats::app::kExitBadInput, "-o " + *why);
  const bool central = ats::db::central::is_central_url(a.db_path);
  if (a.run_id && central)
    return fail("report", ats::app::kExitUsage,
                "--run reads a station's store (--db FILE): the run's samples stay on the station; "
                "the central store serves --device");
  std::optional<ats::db::Database> db;  // the station's file: every --run, and --device unless central
  if (!central) {
    auto opened = ats::app::open_existing_store("report", ats::app::database_path(a.db_path), true);
    if (!opened) return opened.error();
    db.emplace(std::move(opened.value()));
  }
  std::string html, what;
  fs::path out;
  if (a.run_id) {
    auto r = ats::reports::build_run_report(*db, *a.run_id);
    if (!r) return fail("report", ats::app::exit_code_for(r.error()), r.error().message);
    html = std::move(r.value().html);
    what = "run " + std::to_string(*a.run_id) + " (" + r.value().run_guid + "): " +
           std::to_string(r.value().devices) + " device(s), " + std::to_string(r.value().devices_with_fit) +
           " with a fit, " + std::to_string(r.value().charts) + " chart(s)";
    out = a.output.empty() ? fs::path("out/reports") / ("run-" + std::to_string(*a.run_id) + ".html") : fs::path(a.output);
  } else {
    // The device's history from either store: a station's file or the central store.
    std::unique_ptr<ats::db::StoreReader> store;
    if (central) {
      auto opened = ats::db::central::open_store_reader(a.db_path, true);
      if (!opened) return fail("report", ats::app::exit_code_for(opened.error()), opened.error().message);
      store = std::move(opened.value());
    }
    auto r = central ? ats::reports::build_device_report(*store, a.serial)
                     : ats::reports::build_device_report(*db, a.serial);
    if (!r) return fail("report", ats::app::exit_code_for(r.error()), r.error().message);
    html = std::move(r.value().html);
    what = "device " + a.serial + ": " + std::to_string(r.value().runs) + " run(s), " +
           std::to_string(r.value().parameters) + " parameter(s), " + std::to_string(r.value().charts) + " chart(s)";
    out = a.output.empty() ? fs::path("out/reports") / ("device-" + file_safe(a.serial) + ".html") : fs::path(a.output);
  }
  std::string error;
  if (a.output.empty()) {  // the default folder is ours to create
    std::error_code ec;
    fs::create_directories(out.parent_path(), ec);
    if (ec) return fail("report", ats::app::kExitRuntime, out.parent_path().string() + ": cannot create folder: " + ec.message());
  }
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
  auto* run = sub->add_option("--run", args->run_id, "Run id (runs.id): verdict, profile, bias and scale-factor "
                                                     "errors, residuals, fit, events")
                  ->check(ats::app::row_id("run"));
  auto* dev = sub->add_option("--device", args->serial, "Device serial: runs, parameter history, repeatability, "
                                                         "coefficients, exports")->check(ats::app::text_argument());
  run->excludes(dev);
  dev->excludes(run);
  sub->add_option("-o,--output", args->output,
                  "HTML file to write, in an existing folder (default out/reports/run-<ID>.html or "
                  "out/reports/device-<SN>.html)");
  sub->add_option("--db", args->db_path, "Database file (default $ATS_DB, else out/ats.db); with --device also "
                                          "the central store, postgresql://…");
  sub->callback([sub, run, dev] {
    if (run->count() == 0 && dev->count() == 0) throw CLI::RequiredError("--run ID or --device SN");
    (void)sub;
  });
  ats::app::set_run(sub, [args] { return run_report(*args); });
});

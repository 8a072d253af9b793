// fuzz_csv.cpp — the import CSV: check_csv() on any bytes, and the import of what it accepts.
//
// Properties: every issue is one printable line; the count covers the issues kept;
// an accepted file has clean one-line serials, at least one row, times in
// [0, kCsvMaxTimeS] and a start date in the accepted years; importing it into a
// store (one accepted input in 16) succeeds (or is a duplicate of an earlier input)
// and stores exactly its devices and rows — the write pass decodes every line as the
// check did.
#include "harness.hpp"

#include "ats/db/csv_import.hpp"
#include "ats/db/database.hpp"
#include "ats/input/text.hpp"

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

namespace ats::fuzz {
namespace {

/// One store per process in a temporary folder, replaced every kImportsPerStore
/// imports so it stays small (and removed at exit).
class FuzzStore {
 public:
  static constexpr int kImportsPerStore = 200;
  db::Database& get() {
    if (!db_ || imports_ >= kImportsPerStore) reopen();
    ++imports_;
    return *db_;
  }
  ~FuzzStore() {
    db_.reset();
    std::error_code ec;
    if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
  }

 private:
  void reopen() {
    db_.reset();
    std::error_code ec;
    if (dir_.empty()) {
      const char* tmp = std::getenv("TMPDIR");
      std::string tmpl = std::string(tmp && *tmp ? tmp : "/tmp") + "/ats-fuzz-csv-XXXXXX";
      if (::mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("fuzz_csv: mkdtemp failed");
      dir_ = tmpl;
    }
    std::filesystem::remove(dir_ / "fuzz.db", ec);
    std::filesystem::remove(dir_ / "fuzz.db-wal", ec);
    std::filesystem::remove(dir_ / "fuzz.db-shm", ec);
    auto opened = db::Database::open(dir_ / "fuzz.db");
    if (!opened) throw std::runtime_error("fuzz_csv: cannot open the store: " + opened.error().message);
    db_.emplace(std::move(opened.value()));
    imports_ = 0;
  }
  std::filesystem::path dir_;
  std::optional<db::Database> db_;
  int imports_ = 0;
};

FuzzStore& store() {
  static FuzzStore s;
  return s;
}

}  // namespace

int fuzz_csv(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const db::CsvCheck check = db::check_csv(text);
  require(check.issue_count >= check.issues.size(), "issue_count below the issues kept");
  require(check.issues.size() <= db::kCsvDefaultMaxIssues, "more issues kept than the cap");
  for (const auto& i : check.issues) {
    require_one_line(i.message, "issue message");
    require_one_line(i.column, "issue column");
  }
  if (!check.ok()) return 0;

  require(check.rows > 0 && !check.devices.empty(), "accepted without rows");
  for (const auto& d : check.devices) {
    require(!input::one_line_problem(d.serial), "accepted serial \"" + input::printable(d.serial) + "\"");
    require(d.last_time_s >= 0 && d.last_time_s <= db::kCsvMaxTimeS, "accepted time_s out of range");
  }
  for (const std::string* t : {&check.station, &check.lot, &check.model, &check.operator_name})
    require(!input::one_line_problem(*t), "accepted metadata \"" + input::printable(*t) + "\"");
  if (!check.started_at_utc.empty()) {
    const int year = std::atoi(check.started_at_utc.substr(0, 4).c_str());
    require(year >= db::kCsvMinStartYear && year <= db::kCsvMaxStartYear, "accepted start " + check.started_at_utc);
  }

  // The import costs ten times the check: one accepted input in 16 (chosen by its content
  // hash, so a reproducer replays the same way) goes on to the store.
  if (check.content_hash.back() != '0') return 0;
  db::Database& db = store().get();
  const auto r = db::import_csv_text(db, text, "fuzz.csv");
  if (r.failure == db::CsvImportFailure::duplicate) return 0;
  require(r.ok(), "checked file not imported: " + (r.store_error ? r.store_error->message : std::string("?")));
  const auto devices = db.query_int("SELECT COUNT(*) FROM run_devices WHERE run_id = " + std::to_string(r.run.id));
  const auto rows = db.query_int("SELECT COUNT(*) FROM samples WHERE run_id = " + std::to_string(r.run.id));
  require(devices && *devices == static_cast<std::int64_t>(check.devices.size()), "devices stored differ");
  require(rows && *rows == check.rows, "rows stored differ");
  return 0;
}

}  // namespace ats::fuzz

ATS_FUZZ_ENTRY(fuzz_csv)

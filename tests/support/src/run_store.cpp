#include "ats/test/run_store.hpp"

#include "ats/db/database.hpp"
#include "ats/db/readers.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/statement.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace ats::test {

bool StoredRun::has_event(db::EventKind kind, const std::string& prefix) const {
  return find_event(kind, prefix) != nullptr;
}

const db::EventRecord* StoredRun::find_event(db::EventKind kind, const std::string& prefix) const {
  for (const auto& e : events)
    if (e.kind == kind && e.message.rfind(prefix, 0) == 0) return &e;
  return nullptr;
}

std::string StoredRun::event_dump() const {
  std::string out;
  for (const auto& e : events) out += std::to_string(e.time_s) + " " + std::string(db::to_string(e.kind)) + " " + e.message + "\n";
  return out;
}

std::map<std::int64_t, int> StoredRun::readings_per_tick(std::int64_t readings_per_sample) const {
  std::map<std::int64_t, int> ticks;
  for (const auto& s : samples) ++ticks[s.seq / readings_per_sample];
  return ticks;
}

StoredRun read_stored_run(const std::filesystem::path& db_path) {
  StoredRun s;
  auto d = db::Database::open(db_path, db::OpenOptions{.migrate = false, .read_only = true});
  if (!d) {
    ADD_FAILURE() << db_path << ": " << d.error().message;
    return s;
  }
  auto runs = db::Statement::prepare(d.value(), "SELECT id FROM runs ORDER BY id");
  std::vector<db::RowId> ids;
  while (runs.value().step_row()) ids.push_back(runs.value().column_int(0));
  s.run_count = ids.size();
  if (ids.empty()) {
    ADD_FAILURE() << db_path << ": no run stored";
    return s;
  }
  s.run = db::find_run(d.value(), ids[0]).value();
  s.samples = db::read_samples(d.value(), ids[0]).value();
  s.chamber_log = db::read_chamber_log(d.value(), ids[0]).value();
  s.events = db::events_for_run(d.value(), ids[0]).value();
  s.sessions = db::run_sessions(d.value(), ids[0]).value();
  auto ic = db::Statement::prepare(d.value(), "PRAGMA integrity_check");
  if (ic.value().step_row()) s.integrity = ic.value().column_text(0);
  return s;
}

bool wait_for_count(const std::filesystem::path& db_path, const std::string& count_sql, std::int64_t at_least,
                    std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    std::error_code ec;
    if (!std::filesystem::exists(db_path, ec)) continue;
    auto watch = db::Database::open(db_path, db::OpenOptions{.migrate = false, .read_only = true});
    if (!watch) continue;
    auto n = watch.value().query_int(count_sql);
    if (n && n.value() >= at_least) return true;
  }
  return false;
}

}  // namespace ats::test

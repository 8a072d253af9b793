// roles_test.cpp — who may write what in the central store, enforced by the server:
// a station login writes its own station's rows only (row-level security on runs, a
// per-statement check on every row of a run, COPY included); an engineer login reads and
// writes nothing; an exporter records exports only; passwords come from the libpq
// password file, never from the URL.
#include "ats/db/central/admin.hpp"
#include "ats/db/central/store_reader.hpp"
#include "ats/db/central/sync.hpp"
#include "central_fixture.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

namespace ats::db::central {
namespace roles_test {

using testing::CentralDb;
using testing::StationSpec;
using testing::StationStore;

/// A central store with logins <db>_st_a (station ST-A), <db>_eng, <db>_exp, their
/// passwords in a private PGPASSFILE set for this process.
struct Logins {
  CentralDb central;
  test::TempDir dir{"ats-roles"};
  std::string st_a, eng, exp;
  Logins() {
    st_a = central.name + "_st_a";
    eng = central.name + "_eng";
    exp = central.name + "_exp";
    Connection owner = central.connect();
    EXPECT_TRUE(grant_login(owner, st_a, LoginRole::station, "ST-A"));
    EXPECT_TRUE(grant_login(owner, eng, LoginRole::engineer));
    EXPECT_TRUE(grant_login(owner, exp, LoginRole::exporter));
    for (const auto& l : {st_a, eng, exp}) testing::cluster().set_password(l, "pw-" + l, dir / "pgpass");
    ::setenv("PGPASSFILE", (dir / "pgpass").c_str(), 1);
  }
  ~Logins() { ::unsetenv("PGPASSFILE"); }
  Result<Connection> as(const std::string& login) { return Connection::open(testing::cluster().tcp_url(central.name, login)); }
  /// `login`'s connection once the owner has synced a station store made to `spec` into
  /// the central store; fails with the sync's error or the connection's.
  Result<Connection> as_after_owner_synced(const StationSpec& spec, const std::string& login) {
    StationStore store(spec);
    Connection owner = central.connect();
    if (auto synced = sync_store(store.db, owner); !synced) return std::unexpected(synced.error());
    return as(login);
  }
};

StationSpec station(const std::string& name, const std::string& prefix) {
  StationSpec s;
  s.station = name;
  s.serial_prefix = prefix;
  return s;
}

TEST(Roles, AStationLoginSyncsItsOwnRunsAndIsRefusedAnotherStationsWithTheReason) {
  Logins l;
  StationStore a(station("ST-A", "A-")), b(station("ST-B", "B-"));
  auto c = l.as(l.st_a);
  ASSERT_TRUE(c) << c.error().message;
  auto mine = sync_store(a.db, c.value());
  ASSERT_TRUE(mine) << mine.error().message;
  EXPECT_EQ(mine.value().login_station, "ST-A");
  EXPECT_EQ(mine.value().runs_new, 3);
  EXPECT_TRUE(mine.value().refusals.empty());
  auto theirs = sync_store(b.db, c.value());
  ASSERT_TRUE(theirs) << theirs.error().message;
  EXPECT_EQ(theirs.value().runs_new, 0);
  ASSERT_EQ(theirs.value().runs_refused, 3);
  EXPECT_NE(theirs.value().refusals.back().reason.find("station 'ST-B' is not in the central store"), std::string::npos)
      << theirs.value().refusals.back().reason;
  EXPECT_EQ(l.central.count("runs"), 3);
}

TEST(Roles, TheServerItselfRefusesAStationLoginsRowsOfAnotherStation) {
  Logins l;
  // The owner syncs ST-B; then ST-A's login tries to write into it directly, bypassing ats.
  auto c = l.as_after_owner_synced(station("ST-B", "B-"), l.st_a);
  ASSERT_TRUE(c) << c.error().message;
  const std::string b_station = l.central.text("SELECT id FROM stations WHERE name = 'ST-B'");
  auto run = c.value().query("INSERT INTO runs (guid, station_id, status, started_at) VALUES (gen_random_uuid(), $1, "
                             "'completed', now())",
                             {b_station});
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().code, ErrorCode::auth);
  EXPECT_NE(run.error().message.find("row-level security"), std::string::npos) << run.error().message;
  const std::string b_run = l.central.text("SELECT min(id) FROM runs");
  auto copy = c.value().copy_in("COPY events (run_id, time_s, kind, message, created_at) FROM STDIN", [&](std::string& buf) {
    buf += b_run + "\t1\tinfo\tforged\t2026-01-01T00:00:00Z\n";
    return false;
  });
  ASSERT_FALSE(copy);
  EXPECT_NE(copy.error().message.find("writes for station ST-A only: events of run id " + b_run), std::string::npos)
      << copy.error().message;
  EXPECT_EQ(l.central.text("SELECT count(*) FROM events WHERE message = 'forged'"), "0");
}

TEST(Roles, AnEngineerLoginReadsEverythingAndWritesNothing) {
  Logins l;
  auto c = l.as_after_owner_synced(station("ST-A", "A-"), l.eng);
  ASSERT_TRUE(c) << c.error().message;
  CentralStoreReader reader(std::move(c.value()));
  TrendQuery q;
  q.scope = TrendScope::station;
  q.key = "ST-A";
  q.parameter = "bias_tref_g";
  auto series = reader.parameter_series(q);
  ASSERT_TRUE(series) << series.error().message;
  EXPECT_EQ(series.value().size(), 6u);
  StationStore more(station("ST-A", "A2-"));
  auto r = sync_store(more.db, reader.connection());
  ASSERT_FALSE(r) << "an engineer's sync must fail";
  EXPECT_EQ(r.error().code, ErrorCode::auth);
  EXPECT_NE(r.error().message.find("permission denied"), std::string::npos) << r.error().message;
  EXPECT_EQ(l.central.count("devices"), 2);
}

TEST(Roles, AnExporterRecordsExportsButCannotAddRuns) {
  Logins l;
  auto c = l.as_after_owner_synced(station("ST-A", "A-"), l.exp);
  ASSERT_TRUE(c) << c.error().message;
  CentralStoreReader reader(std::move(c.value()));
  auto dev = reader.find_device("A-1");
  ASSERT_TRUE(dev);
  auto fits = reader.fits_for_device(dev.value().id);
  ASSERT_TRUE(fits);
  ASSERT_EQ(fits.value().size(), 1u);
  NewCoefficientSet set;
  set.fit_id = fits.value().back().id;
  set.device_id = dev.value().id;
  set.format = "ats-coef-v1-bin";
  set.blob = "\x01\x02";
  set.exported_by = "firmware";
  auto id = reader.insert_coefficient_set(set);
  ASSERT_TRUE(id) << id.error().message;
  auto run = reader.connection().query("INSERT INTO lots (name) VALUES ('X')");
  ASSERT_FALSE(run);
  EXPECT_EQ(run.error().code, ErrorCode::auth);
}

TEST(Roles, PasswordsComeFromThePasswordFileNeverFromTheUrl) {
  Logins l;
  std::string url = testing::cluster().tcp_url(l.central.name, l.st_a);
  url.insert(url.find('@'), ":pw-" + l.st_a);
  auto with_password = Connection::open(url);
  ASSERT_FALSE(with_password);
  EXPECT_EQ(with_password.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(with_password.error().message.find("PGPASSFILE"), std::string::npos) << with_password.error().message;
  EXPECT_EQ(with_password.error().message.find("pw-" + l.st_a), std::string::npos) << "the password is not echoed";
  auto keyword = Connection::open(testing::cluster().tcp_url(l.central.name, l.st_a) + "?password=x");
  ASSERT_FALSE(keyword);
  EXPECT_EQ(keyword.error().code, ErrorCode::invalid_argument);

  ::setenv("PGPASSFILE", (l.dir / "missing").c_str(), 1);
  auto none = l.as(l.st_a);
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().code, ErrorCode::auth);
  EXPECT_NE(none.error().message.find("PGPASSFILE"), std::string::npos) << none.error().message;
  ::setenv("PGPASSFILE", (l.dir / "pgpass").c_str(), 1);
  EXPECT_TRUE(l.as(l.st_a)) << "the same login with the password file";
}

}  // namespace roles_test
}  // namespace ats::db::central

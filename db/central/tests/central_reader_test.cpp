// central_reader_test.cpp — the same runs give the same rows and numbers from the
// station's SQLite store and from the central store: trend series for every scope and
// filter (values bit for bit, same order and run numbering), the views, and everything
// the device report and export read (the current fit by the same rule; a pin stays on the
// station); unknown keys fail with the same words.
#include "ats/db/central/store_reader.hpp"
#include "ats/db/central/sync.hpp"
#include "ats/db/fits.hpp"
#include "ats/db/repository.hpp"
#include "ats/db/trend_gen.hpp"
#include "central_fixture.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>

namespace ats::db::central {
namespace central_reader_test {

using testing::CentralDb;

// SQL aggregates over the same doubles in another order (SQLite's sum vs PostgreSQL's
// float8 accumulator): a few ulps of the values' size; 1e-12 relative is ample for bias
// ~1e-3 g and scale factors ~1.3 mA/g.
constexpr double kAggregateRelTol = 1e-12;

/// A trend-gen store (30 devices × 12 runs, 3 lots, 3 stations) and the same synced.
struct Both {
  test::TempDir dir{"ats-reader"};
  Database db;
  CentralDb central;
  std::unique_ptr<CentralStoreReader> pg;
  SqliteStoreReader lite;
  Both() : db(Database::open(dir / "trend.db").value()), lite(db) {
    TrendGenOptions o;
    o.devices = 30;
    o.runs_per_device = 12;
    o.lots = 3;
    o.stations = 3;
    o.step_run_min = 6;
    o.step_run_max = 9;
    EXPECT_TRUE(generate_trend_store(db, o));
    Connection c = central.connect();
    auto r = sync_store(db, c);
    EXPECT_TRUE(r) << r.error().message;
    EXPECT_EQ(r.value().runs_new, 360);
    pg = std::make_unique<CentralStoreReader>(central.connect());
  }
};

void expect_same_series(const std::vector<TrendPoint>& a, const std::vector<TrendPoint>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(what + " point " + std::to_string(i));
    EXPECT_EQ(a[i].guid, b[i].guid);
    EXPECT_EQ(a[i].serial, b[i].serial);
    EXPECT_EQ(a[i].model, b[i].model);
    EXPECT_EQ(a[i].lot, b[i].lot);
    EXPECT_EQ(a[i].station, b[i].station);
    EXPECT_EQ(a[i].started_at_utc, b[i].started_at_utc);
    EXPECT_EQ(a[i].value, b[i].value) << "bit for bit";
    EXPECT_EQ(a[i].sigma, b[i].sigma);
    EXPECT_EQ(a[i].unit, b[i].unit);
    EXPECT_EQ(a[i].device_run_index, b[i].device_run_index);
  }
}

TrendQuery query(TrendScope scope, const std::string& key, const std::string& param) {
  TrendQuery q;
  q.scope = scope;
  q.key = key;
  q.parameter = param;
  return q;
}

TEST(CentralReader, EveryTrendScopeAndFilterGivesTheSameSeriesFromBothStores) {
  Both s;
  std::vector<std::pair<std::string, TrendQuery>> queries{
      {"device", query(TrendScope::device, "TG-0007", "bias_tref_g")},
      {"lot", query(TrendScope::lot, "TLOT-02", "sf_tref")},
      {"station", query(TrendScope::station, "TST-3", "residual_rms_ug")},
      {"all", query(TrendScope::all, "", "bias_tref_g")},
  };
  TrendQuery since = query(TrendScope::lot, "TLOT-01", "bias_tref_g");
  since.since_utc = "2026-01-06";
  queries.emplace_back("lot since", since);
  TrendQuery filtered = query(TrendScope::all, "", "tau_s");
  filtered.lot_filter = "TLOT-03";
  filtered.station_filter = "TST-1";
  queries.emplace_back("all, lot and station filters", filtered);
  for (const auto& [what, q] : queries) {
    auto a = s.lite.parameter_series(q);
    auto b = s.pg->parameter_series(q);
    ASSERT_TRUE(a) << a.error().message;
    ASSERT_TRUE(b) << b.error().message;
    ASSERT_FALSE(a.value().empty()) << what;
    expect_same_series(a.value(), b.value(), what);
  }
}

TEST(CentralReader, UnknownKeysAndParametersFailWithTheSameWordsNamingTheStore) {
  Both s;
  for (const auto& q : {query(TrendScope::device, "NOPE-1", "bias_tref_g"), query(TrendScope::lot, "TLOT-02", "nope_g")}) {
    auto a = s.lite.parameter_series(q);
    auto b = s.pg->parameter_series(q);
    ASSERT_FALSE(a);
    ASSERT_FALSE(b);
    EXPECT_EQ(a.error().code, b.error().code);
    // the same words, each naming its own store (ats/db/names.hpp)
    auto unnamed = [](std::string m, const std::string& store) {
      const auto at = m.find(store);
      return at == std::string::npos ? m : m.replace(at, store.size(), "<store>");
    };
    EXPECT_EQ(unnamed(a.error().message, s.lite.name()), unnamed(b.error().message, s.pg->name()));
    EXPECT_NE(b.error().message.find(s.pg->name()), std::string::npos) << b.error().message;
  }
}

/// Rows of a view from both stores, keyed by its first `keys` columns, numeric columns
/// compared within kAggregateRelTol.
void expect_same_view(Both& s, const std::string& view, int keys, const std::string& order) {
  auto st = Statement::prepare(s.db, "SELECT * FROM " + view + " ORDER BY " + order);
  ASSERT_TRUE(st);
  Connection c = s.central.connect();
  auto rows = c.query("SELECT * FROM " + view + " ORDER BY " + order);
  ASSERT_TRUE(rows) << rows.error().message;
  int n = 0;
  while (st.value().step_row()) {
    ASSERT_LT(n, rows.value().size()) << view;
    for (int col = 0; col < st.value().column_count(); ++col) {
      SCOPED_TRACE(view + " row " + std::to_string(n) + " column " + std::to_string(col));
      if (col < keys || st.value().column_is_null(col) || sqlite3_column_type(st.value().handle(), col) == SQLITE_TEXT) {
        EXPECT_EQ(st.value().column_text(col), rows.value().text(n, col));
        continue;
      }
      const double a = st.value().column_double(col), b = rows.value().real(n, col);
      EXPECT_LE(std::fabs(a - b), kAggregateRelTol * std::max(std::fabs(a), std::fabs(b))) << a << " vs " << b;
    }
    ++n;
  }
  EXPECT_EQ(n, rows.value().size()) << view;
  EXPECT_GT(n, 0) << view;
}

TEST(CentralReader, TheViewsGiveTheSameNumbersAsTheStationsViews) {
  Both s;
  expect_same_view(s, "v_lot_parameter_summary", 2, "lot, parameter");
  expect_same_view(s, "v_station_parameter_summary", 2, "station, parameter");
  expect_same_view(s, "v_device_parameter_imr", 3, "serial, parameter");
  expect_same_view(s, "v_device_parameter_stats", 3, "serial, parameter");
  expect_same_view(s, "v_lot_parameter_stats", 2, "lot, parameter");
}

TEST(CentralReader, WhatTheDeviceReportAndExportReadIsTheSameFromBothStores) {
  testing::StationStore station;
  Database& db = station.db;
  CentralDb central;
  Connection c = central.connect();
  ASSERT_TRUE(sync_store(db, c));
  SqliteStoreReader lite(db);
  CentralStoreReader pg(central.connect());
  auto da = lite.find_device("A-2").value(), db2 = pg.find_device("A-2").value();
  EXPECT_EQ(da.model, db2.model);
  EXPECT_EQ(da.lot, db2.lot);
  EXPECT_EQ(pg.find_device_by_id(db2.id).value().serial, "A-2");
  auto ra = lite.runs_for_device(da.id).value(), rb = pg.runs_for_device(db2.id).value();
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i].guid, rb[i].guid);
    EXPECT_EQ(ra[i].station, rb[i].station);
    EXPECT_EQ(ra[i].started_at_utc, rb[i].started_at_utc);
    EXPECT_EQ(ra[i].ended_at_utc, rb[i].ended_at_utc);
    EXPECT_EQ(ra[i].status, rb[i].status);
    EXPECT_EQ(ra[i].plan_toml, rb[i].plan_toml);
    auto ea = lite.events_for_run(ra[i].id).value(), eb = pg.events_for_run(rb[i].id).value();
    ASSERT_EQ(ea.size(), eb.size());
    for (std::size_t k = 0; k < ea.size(); ++k) {
      EXPECT_EQ(ea[k].message, eb[k].message);
      EXPECT_EQ(ea[k].detail_json, eb[k].detail_json);
      EXPECT_EQ(ea[k].created_at_utc, eb[k].created_at_utc);
    }
  }
  EXPECT_EQ(lite.parameter_names(da.id).value(), pg.parameter_names(db2.id).value());
  auto ha = lite.parameter_history(da.id, "sf_tref").value(), hb = pg.parameter_history(db2.id, "sf_tref").value();
  ASSERT_EQ(ha.size(), hb.size());
  for (std::size_t i = 0; i < ha.size(); ++i) {
    EXPECT_EQ(ha[i].value, hb[i].value);
    EXPECT_EQ(ha[i].sigma, hb[i].sigma);
  }
  auto fa = lite.fits_for_device(da.id).value(), fb = pg.fits_for_device(db2.id).value();
  ASSERT_EQ(fa.size(), 1u);
  ASSERT_EQ(fb.size(), 1u);
  EXPECT_EQ(fa[0].result_json, fb[0].result_json);
  EXPECT_EQ(fa[0].created_at_utc, fb[0].created_at_utc) << "the blob's fit identity hashes both";
  EXPECT_EQ(pg.find_fit(fb[0].id).value().model, fa[0].model);
  EXPECT_EQ(lite.fit_run_ids(fa[0].id).value().size(), pg.fit_run_ids(fb[0].id).value().size());
  auto ca = lite.coefficient_sets_for_device(da.id).value(), cb = pg.coefficient_sets_for_device(db2.id).value();
  ASSERT_EQ(cb.size(), 1u);
  EXPECT_EQ(ca[0].blob, cb[0].blob);
  EXPECT_EQ(ca[0].crc32, cb[0].crc32);
  EXPECT_EQ(ca[0].exported_at_utc, cb[0].exported_at_utc);
  const std::vector<std::uint8_t> bytes(cb[0].blob.begin(), cb[0].blob.end());
  EXPECT_EQ(lite.exports_with_blob(bytes).value().size(), 2u) << "both devices carry the fixture's blob";
  EXPECT_EQ(pg.exports_with_blob(bytes).value().size(), 2u);
  auto missing = pg.find_device("NOPE");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().code, db::ErrorCode::not_found);
}

TEST(CentralReader, TheCurrentFitIsChosenByTheSameRuleFromBothStoresAndAPinStaysOnTheStation) {
  // GIVEN a device with a full-range fit, a newer half-range one and a newest incomplete one
  testing::StationStore station;
  Database& db = station.db;
  const DeviceRecord dev = find_device(db, "A-2").value();
  const auto runs = fit_run_ids(db, fits_for_device(db, dev.id).value().front().id).value();
  const auto add = [&](const std::string& created, const std::string& range, bool incomplete) {
    NewFit f;
    f.model = "bias_sf";
    f.result_json = R"({"temp_range_c":)" + range + (incomplete ? R"(,"incomplete":true})" : "}");
    f.created_at_utc = created;
    f.device_id = dev.id;
    f.incomplete = incomplete;
    return insert_fit(db, f, runs).value();
  };
  const RowId full = add("2026-12-01T10:00:00.000Z", "[-39.6,70.2]", false);
  const RowId half = add("2026-12-01T11:00:00.000Z", "[17.5,74.9]", false);
  add("2026-12-01T12:00:00.000Z", "[-40.0,70.0]", true);
  // and the half-range one pinned on the station
  ASSERT_TRUE(pin_fit(db, half, "alice"));
  CentralDb central;
  Connection c = central.connect();
  ASSERT_TRUE(sync_store(db, c));
  SqliteStoreReader lite(db);
  CentralStoreReader pg(central.connect());
  // THEN the station's current fit is its pin, the central store's the rule's choice (the
  // full-range complete fit, read from result_json), and unpinned both stores agree
  const auto station_pinned = lite.current_fit(dev.id).value();
  ASSERT_TRUE(station_pinned);
  EXPECT_EQ(station_pinned->fit.id, half);
  EXPECT_TRUE(station_pinned->pinned);
  const auto central_current = pg.current_fit(pg.find_device("A-2").value().id).value();
  ASSERT_TRUE(central_current);
  EXPECT_FALSE(central_current->pinned);
  EXPECT_TRUE(central_current->fit.temp_min_c.has_value());
  ASSERT_TRUE(unpin_fit(db, dev.id).value());
  const auto station_rule = lite.current_fit(dev.id).value();
  ASSERT_TRUE(station_rule);
  EXPECT_EQ(station_rule->fit.id, full);
  EXPECT_EQ(central_current->fit.result_json, station_rule->fit.result_json);
  EXPECT_EQ(central_current->fit.created_at_utc, station_rule->fit.created_at_utc);
}

}  // namespace central_reader_test
}  // namespace ats::db::central

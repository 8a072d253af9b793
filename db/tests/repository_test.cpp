// repository_test.cpp — stations, lots, devices, runs, run devices, events.
#include "ats/db/repository.hpp"
#include "store_fixture.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <set>

namespace ats::db {
namespace {

class Repository : public testing::StoreFixture {
 protected:
  RunRef new_run(const std::string& station, const std::string& started_at) {
    NewRun nr;
    nr.station = station;
    nr.operator_name = "alice";
    nr.plan_path = "plans/p.toml";
    nr.plan_toml = "[plan]\nname = \"p\"\n";
    nr.started_at_utc = started_at;
    auto r = create_run(db(), nr);
    EXPECT_TRUE(r) << (r ? "" : r.error().message);
    return r ? r.value() : RunRef{};
  }
};

TEST_F(Repository, UpsertingTheSameStationLotAndDeviceTwiceReturnsTheSameIds) {
  const auto s1 = upsert_station(db(), "ST-1", "bay 3");
  const auto s2 = upsert_station(db(), "ST-1");
  ASSERT_TRUE(s1 && s2);
  EXPECT_EQ(s1.value(), s2.value());
  EXPECT_EQ(db().query_int("SELECT count(*) FROM stations WHERE location = 'bay 3'").value(), 1)
      << "an empty location must not overwrite the stored one";

  const auto d1 = upsert_device(db(), {"SN001", "QA-2000", "LOT-A"});
  const auto d2 = upsert_device(db(), {"SN001", "", ""});
  ASSERT_TRUE(d1 && d2);
  EXPECT_EQ(d1.value(), d2.value());
  auto dev = find_device(db(), "SN001");
  ASSERT_TRUE(dev);
  EXPECT_EQ(dev.value().model, "QA-2000");
  EXPECT_EQ(dev.value().lot, "LOT-A");
}

TEST_F(Repository, MovingADeviceToAnotherLotUpdatesItsLot) {
  ASSERT_TRUE(upsert_device(db(), {"SN002", "QA-2000", "LOT-A"}));
  ASSERT_TRUE(upsert_device(db(), {"SN002", "QA-2000", "LOT-B"}));
  EXPECT_EQ(find_device(db(), "SN002").value().lot, "LOT-B");
  EXPECT_TRUE(list_devices_in_lot(db(), "LOT-A").value().empty());
  EXPECT_EQ(list_devices_in_lot(db(), "LOT-B").value().size(), 1u);
}

TEST_F(Repository, AnEmptySerialIsRefusedAsInvalid) {
  auto r = upsert_device(db(), {"", "QA-2000", "LOT-A"});
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, ErrorCode::invalid_argument);
  EXPECT_NE(r.error().message.find("devices.serial"), std::string::npos);
}

TEST_F(Repository, ANewRunIsRunningWithAVersion4GuidAndItsPlanSnapshot) {
  const RunRef ref = new_run("ST-1", "2026-12-01T08:00:00.000Z");
  static const std::regex kGuidV4("^[0-9a-f]{8}-[0-9a-f]{4}-4[0-9a-f]{3}-[89ab][0-9a-f]{3}-[0-9a-f]{12}$");
  EXPECT_TRUE(std::regex_match(ref.guid, kGuidV4)) << ref.guid;
  auto run = find_run_by_guid(db(), ref.guid);
  ASSERT_TRUE(run) << run.error().message;
  EXPECT_EQ(run.value().id, ref.id);
  EXPECT_EQ(run.value().status, RunStatus::running);
  EXPECT_EQ(run.value().station, "ST-1");
  EXPECT_EQ(run.value().operator_name, "alice");
  EXPECT_EQ(run.value().plan_toml, "[plan]\nname = \"p\"\n");
  EXPECT_EQ(run.value().started_at_utc, "2026-12-01T08:00:00.000Z");
  EXPECT_FALSE(run.value().ended_at_utc.has_value());
  EXPECT_FALSE(run.value().software_version.empty());
}

TEST_F(Repository, GuidsDoNotRepeat) {
  constexpr int kDraws = 2000;  // enough to catch a broken generator, fast
  std::set<std::string> seen;
  for (int i = 0; i < kDraws; ++i) seen.insert(generate_guid_v4());
  EXPECT_EQ(seen.size(), static_cast<std::size_t>(kDraws));
}

TEST_F(Repository, SettingAFinalStatusRecordsTheEndTimeAndRunningClearsIt) {
  const RunRef ref = new_run("ST-1", "");
  ASSERT_TRUE(set_run_status(db(), ref.id, RunStatus::completed, "2026-12-01T18:00:00.000Z"));
  auto run = find_run(db(), ref.id).value();
  EXPECT_EQ(run.status, RunStatus::completed);
  EXPECT_EQ(run.ended_at_utc.value_or(""), "2026-12-01T18:00:00.000Z");
  ASSERT_TRUE(set_run_status(db(), ref.id, RunStatus::running));
  EXPECT_FALSE(find_run(db(), ref.id).value().ended_at_utc.has_value());
}

TEST_F(Repository, ChangingTheStatusOfAMissingRunIsNotFound) {
  auto s = set_run_status(db(), 4242, RunStatus::aborted);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::not_found);
  EXPECT_FALSE(find_run(db(), 4242));
  EXPECT_EQ(find_run_by_guid(db(), "nope").error().code, ErrorCode::not_found);
}

TEST_F(Repository, RunsLeftRunningAreMarkedInterruptedOnlyForTheGivenStation) {
  const RunRef a = new_run("ST-1", "");
  const RunRef b = new_run("ST-2", "");
  auto n = mark_interrupted_runs(db(), "ST-1");
  ASSERT_TRUE(n);
  EXPECT_EQ(n.value(), 1);
  EXPECT_EQ(find_run(db(), a.id).value().status, RunStatus::interrupted);
  EXPECT_TRUE(find_run(db(), a.id).value().ended_at_utc.has_value());
  EXPECT_EQ(find_run(db(), b.id).value().status, RunStatus::running);
}

TEST_F(Repository, RunsAreListedPerDeviceLotAndStationOldestFirst) {
  const RowId d1 = upsert_device(db(), {"SN1", "QA", "LOT-A"}).value();
  const RowId d2 = upsert_device(db(), {"SN2", "QA", "LOT-B"}).value();
  const RunRef late = new_run("ST-1", "2026-12-03T08:00:00.000Z");
  const RunRef early = new_run("ST-2", "2026-12-01T08:00:00.000Z");
  ASSERT_TRUE(add_run_device(db(), {late.id, d1, 1, 101, 1000.0}));
  ASSERT_TRUE(add_run_device(db(), {early.id, d1, 2, 102, std::nullopt}));
  ASSERT_TRUE(add_run_device(db(), {early.id, d2, 3, 103, std::nullopt}));

  auto for_d1 = list_runs_for_device(db(), d1).value();
  ASSERT_EQ(for_d1.size(), 2u);
  EXPECT_EQ(for_d1[0].id, early.id);
  EXPECT_EQ(for_d1[1].id, late.id);
  EXPECT_EQ(list_runs_for_device(db(), d2).value().size(), 1u);
  auto lot_b = list_runs_for_lot(db(), "LOT-B").value();
  ASSERT_EQ(lot_b.size(), 1u);
  EXPECT_EQ(lot_b[0].id, early.id);
  auto st1 = list_runs_for_station(db(), "ST-1").value();
  ASSERT_EQ(st1.size(), 1u);
  EXPECT_EQ(st1[0].id, late.id);

  auto devices = list_run_devices(db(), late.id).value();
  ASSERT_EQ(devices.size(), 1u);
  EXPECT_EQ(devices[0].channel.value_or(0), 101);
  EXPECT_DOUBLE_EQ(devices[0].load_ohm.value_or(0.0), 1000.0);
}

TEST_F(Repository, AddingAnUnknownDeviceToARunIsNotFound) {
  const RunRef run = new_run("ST-1", "");
  auto s = add_run_device(db(), {run.id, 999, std::nullopt, std::nullopt, std::nullopt});
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, ErrorCode::not_found);
}

TEST_F(Repository, EventsComeBackInTimeOrderWithTheirKindAndJsonDetail) {
  const RunRef run = new_run("ST-1", "");
  ASSERT_TRUE(add_event(db(), {run.id, 120.0, EventKind::fault, "chamber timeout", R"({"register":100})"}));
  ASSERT_TRUE(add_event(db(), {run.id, 10.0, EventKind::state, "soak -> ramp", ""}));
  ASSERT_TRUE(add_event(db(), {run.id, 60.0, EventKind::operator_action, "door checked", ""}));
  auto events = events_for_run(db(), run.id).value();
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, EventKind::state);
  EXPECT_EQ(events[1].kind, EventKind::operator_action);
  EXPECT_EQ(events[2].kind, EventKind::fault);
  EXPECT_EQ(events[2].detail_json, R"({"register":100})");
  EXPECT_EQ(db().query_int("SELECT count(*) FROM events WHERE kind = 'operator'").value(), 1);
}

TEST_F(Repository, AnEventWithInvalidJsonOrForAMissingRunIsRefused) {
  const RunRef run = new_run("ST-1", "");
  auto bad = add_event(db(), {run.id, 1.0, EventKind::info, "x", "{not json"});
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, ErrorCode::invalid_argument);
  auto orphan = add_event(db(), {run.id + 100, 1.0, EventKind::info, "x", ""});
  ASSERT_FALSE(orphan);
  EXPECT_EQ(orphan.error().code, ErrorCode::not_found);
}

TEST_F(Repository, EnumTextFormsRoundTrip) {
  for (RunStatus s : {RunStatus::running, RunStatus::completed, RunStatus::aborted, RunStatus::interrupted}) {
    EXPECT_EQ(parse_run_status(to_string(s)), s);
  }
  for (EventKind k : {EventKind::state, EventKind::fault, EventKind::operator_action, EventKind::training,
                      EventKind::info, EventKind::warning}) {
    EXPECT_EQ(parse_event_kind(to_string(k)), k);
  }
  EXPECT_FALSE(parse_run_status("done"));
}

}  // namespace
}  // namespace ats::db

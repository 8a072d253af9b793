// `ats serve` as a user meets it: the real executable, the virtual rig (scaled time)
// behind a plan in its plans folder, and an HTTP client. What it refuses (no token,
// a foreign Host, a body that is not JSON, a plan that does not validate, a second run
// on a busy chamber), and that a run outlives the UI and is found again.
//
// These tests take seconds (real runs of fixtures/plans/ui-short.toml, ≈ 100 s of
// simulated time at ×4 and ×20) because that is what they are about.
#include "ats/db/database.hpp"
#include "ats/db/repository.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"
#include "serve_station.hpp"

#include <gtest/gtest.h>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <signal.h>

#include <chrono>
#include <thread>

namespace ats::station::serve {
namespace serve_http_test {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

/// A station: the rig, a plans folder with ui.toml pointing at it, `ats serve`.
struct Station {
  test::TempDir dir{"ats-serve"};
  fs::path db = dir.path() / "ats.db";
  fs::path plans = dir.path() / "plans";
  serve_station::RigPlan rig;
  serve_station::ServeProcess serve;
  std::vector<pid_t> runs;  ///< station processes this test started (stopped at the end)

  explicit Station(double time_scale) : rig(serve_station::start_rig_plan(dir.path(), plans, "ui.toml", time_scale)) {}
  ~Station() {
    for (pid_t p : runs) ::kill(p, SIGKILL);  // only after a failure is one still there
  }
  void start_serve() { serve = serve_station::ServeProcess::start(db, plans); }

  json get(const std::string& path) const {
    auto r = serve.client().Get(path.c_str());
    EXPECT_TRUE(r) << path;
    if (r) {
      EXPECT_EQ(r->status, 200) << path << ": " << r->body;
    }
    return r ? json::parse(r->body, nullptr, false) : json();
  }
  httplib::Result post(const std::string& path, const json& body, bool with_token = true) const {
    return serve.post(path, body, with_token);
  }
  json start_body(const std::string& serial1 = "SN-0001") const {
    return serve_station::ServeProcess::start_body("ui.toml", serial1, "SN-0002");
  }
  /// Wait until run `id` is no longer live (its process ended), at most `limit`.
  bool wait_until_not_live(db::RowId id, std::chrono::seconds limit) const {
    for (auto end = std::chrono::steady_clock::now() + limit; std::chrono::steady_clock::now() < end;) {
      bool live = false;
      const json l = get("/api/live");
      for (const auto& r : l.value("runs", json::array())) live = live || r["run_id"] == id;
      if (!live) return true;
      std::this_thread::sleep_for(200ms);
    }
    return false;
  }
  std::vector<std::string> event_messages(db::RowId id) const {
    auto conn = db::Database::open(db);
    std::vector<std::string> out;
    const auto events = db::events_for_run(conn.value(), id);
    for (const auto& e : events.value()) out.push_back(e.message);
    return out;
  }
};

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(), [&](const auto& l) { return l.find(text) != std::string::npos; });
}

TEST(ServeHttp, RefusesWhatItMustAndStartsOneRunPerChamber) {
  Station s(4.0);  // slow enough that the run is still going when the second start comes
  s.start_serve();
  // The page: same-origin policy, no external source.
  auto page = s.serve.client().Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Security-Policy").find("default-src 'self'"), std::string::npos);
  EXPECT_EQ(s.get("/api/plans")["plans"][0]["name"], "ui.toml");

  // No token → 401; a foreign Host → 403; not JSON → 415; nothing started.
  auto no_token = s.post("/api/runs", s.start_body(), false);
  ASSERT_TRUE(no_token);
  EXPECT_EQ(no_token->status, 401);
  EXPECT_NE(no_token->body.find("needs the token"), std::string::npos);
  httplib::Headers foreign{{"Host", "attacker.example:80"}, {"X-ATS-Token", s.serve.token}};
  auto rebound = s.serve.client().Post("/api/runs", foreign, s.start_body().dump(), "application/json");
  ASSERT_TRUE(rebound);
  EXPECT_EQ(rebound->status, 403);
  auto text = s.serve.client().Post("/api/runs", {{"X-ATS-Token", s.serve.token}}, s.start_body().dump(), "text/plain");
  ASSERT_TRUE(text);
  EXPECT_EQ(text->status, 415);
  // A plan that does not validate with the values → 422, each field named.
  auto bad = s.post("/api/runs", s.start_body(""));
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 422) << bad->body;
  const json bad_body = json::parse(bad->body, nullptr, false);
  ASSERT_TRUE(bad_body.contains("field_errors")) << bad->body;
  EXPECT_EQ(bad_body["field_errors"].at(0).at("field"), "serial[1]");
  EXPECT_TRUE(s.get("/api/runs")["runs"].empty());
  // The page's live check: a serial typed into both slots is the duplicate it is (the
  // query keeps both), not a missing slot.
  const json twice = s.get("/api/plans/ui.toml/check?serial=SN-0001&serial=SN-0001&operator=T.%20O&lot=L-1");
  EXPECT_FALSE(twice.value("ok", true)) << twice.dump();
  ASSERT_FALSE(twice["field_errors"].empty()) << twice.dump();
  EXPECT_EQ(twice["field_errors"].at(0).at("field"), "serial[2]") << twice.dump();
  EXPECT_EQ(s.get("/api/plans/ui.toml/check?serial=SN-0001&serial=SN-0002&operator=T.%20O&lot=L-1")["ok"], true);

  // A valid start → 201 and a live run; a second run on the same chamber → 409.
  auto ok = s.post("/api/runs", s.start_body());
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 201) << ok->body;
  const json started = json::parse(ok->body);
  s.runs.push_back(started["pid"].get<pid_t>());
  const db::RowId id = started["run_id"];
  EXPECT_EQ(s.get("/api/live")["runs"][0]["run_id"], id);
  auto busy = s.post("/api/runs", s.start_body("SN-0003"));
  ASSERT_TRUE(busy);
  EXPECT_EQ(busy->status, 409);
  EXPECT_NE(busy->body.find("chamber tcp://127.0.0.1:" + std::to_string(s.rig.rig->endpoints().chamber_port) +
                            " unit 1 is in use by run " + std::to_string(id)),
            std::string::npos)
      << busy->body;

  // An action must say who; abort ends the run as aborted, both stored with the name.
  auto nobody = s.post("/api/runs/" + std::to_string(id) + "/abort", {{"by", " "}});
  ASSERT_TRUE(nobody);
  EXPECT_EQ(nobody->status, 400);
  auto abort = s.post("/api/runs/" + std::to_string(id) + "/abort", {{"by", "Shift Lead"}});
  ASSERT_TRUE(abort);
  EXPECT_EQ(abort->status, 202) << abort->body;
  ASSERT_TRUE(s.wait_until_not_live(id, 60s));
  EXPECT_EQ(s.get("/api/runs/" + std::to_string(id))["run"]["status"], "aborted");
  const auto events = s.event_messages(id);
  EXPECT_TRUE(contains(events, "start of plan ui.toml by Test Operator (ats serve, 127.0.0.1:"));
  EXPECT_TRUE(contains(events, "abort request by Shift Lead (ats serve, 127.0.0.1:"));
  EXPECT_TRUE(contains(events, "abort requested"));  // the engine's own operator event
  auto late = s.post("/api/runs/" + std::to_string(id) + "/pause", {{"by", "Shift Lead"}});
  ASSERT_TRUE(late);
  EXPECT_EQ(late->status, 409);
}

TEST(ServeHttp, ARunGoesOnWhenTheUiDiesAndIsFoundAgain) {
  Station s(20.0);
  s.start_serve();
  auto ok = s.post("/api/runs", s.start_body());
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 201) << ok->body;
  const json started = json::parse(ok->body);
  const pid_t pid = started["pid"];
  s.runs.push_back(pid);
  const db::RowId id = started["run_id"];

  // WHEN the UI is killed (no chance to clean up) THEN the run goes on
  s.serve.child->signal(SIGKILL);
  (void)s.serve.child->wait(10s);
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(::kill(pid, 0), 0) << "the run died with the UI";

  // AND a new ats serve finds it again, streams it and can steer it
  s.start_serve();
  EXPECT_NE(s.serve.child->stdout_text().find("re-attached to run " + started["guid"].get<std::string>()), std::string::npos)
      << s.serve.child->stdout_text();
  ASSERT_EQ(s.get("/api/live")["runs"].size(), 1u);
  std::string stream;
  auto sse = s.serve.client().Get(("/api/runs/" + std::to_string(id) + "/stream").c_str(), [&](const char* data, size_t n) {
    stream.append(data, n);
    return stream.find("event: progress") == std::string::npos;  // stop after the first live update
  });
  EXPECT_EQ(stream.rfind("retry: ", 0), 0u) << stream.substr(0, 200);
  EXPECT_NE(stream.find("event: snapshot"), std::string::npos);
  EXPECT_NE(stream.find("event: progress"), std::string::npos);

  auto pause = s.post("/api/runs/" + std::to_string(id) + "/pause", {{"by", "Night Shift"}});
  ASSERT_TRUE(pause);
  EXPECT_EQ(pause->status, 202) << pause->body;
  bool paused = false;
  for (int i = 0; i < 100 && !paused; ++i, std::this_thread::sleep_for(100ms))
    paused = s.get("/api/runs/" + std::to_string(id))["state"] == "paused";
  EXPECT_TRUE(paused);
  auto resume = s.post("/api/runs/" + std::to_string(id) + "/resume", {{"by", "Night Shift"}});
  ASSERT_TRUE(resume);
  EXPECT_EQ(resume->status, 202);
  ASSERT_TRUE(s.wait_until_not_live(id, 120s));
  const json end = s.get("/api/runs/" + std::to_string(id));
  EXPECT_EQ(end["run"]["status"], "completed");
  EXPECT_EQ(end["verdicts"].size(), 2u);
  const auto events = s.event_messages(id);
  EXPECT_TRUE(contains(events, "pause request by Night Shift"));
  EXPECT_TRUE(contains(events, "resume request by Night Shift"));
}

TEST(ServeHttp, ARunStartedByHandInATerminalAppearsAndCanBeSteered) {
  Station s(4.0);  // slow enough to act on it before it ends
  s.start_serve();
  // An operator starts a run in a terminal, on the same database, not through the UI.
  test::Child by_hand = test::Child::spawn_ats({"run", s.rig.plan.string(), "--db", s.db.string(), "--json"});
  s.runs.push_back(by_hand.pid());
  json card;
  for (int i = 0; i < 150 && card.is_null(); ++i, std::this_thread::sleep_for(100ms)) {
    const json live = s.get("/api/live");
    for (const auto& r : live["runs"])
      if (r["pid"] == by_hand.pid()) card = r;
  }
  ASSERT_FALSE(card.is_null()) << "the terminal's run never showed as live: " << s.serve.child->stdout_text()
                               << s.get("/api/live").dump();
  const db::RowId id = card["run_id"];
  EXPECT_EQ(card["plan"], "ui.toml");
  EXPECT_NE(s.serve.child->stdout_text().find("started outside this ats serve"), std::string::npos);

  // Its chamber is busy for the UI too.
  auto second = s.post("/api/runs", s.start_body("SN-0009"));
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 409) << second->body;
  EXPECT_NE(second->body.find("in use by run " + std::to_string(id)), std::string::npos) << second->body;

  // Steered from the page: abort reaches the terminal's process.
  auto abort = s.post("/api/runs/" + std::to_string(id) + "/abort", {{"by", "Day Shift"}});
  ASSERT_TRUE(abort);
  EXPECT_EQ(abort->status, 202) << abort->body;
  EXPECT_NE(by_hand.wait(60s), test::kTimedOut);
  ASSERT_TRUE(s.wait_until_not_live(id, 30s));
  EXPECT_EQ(s.get("/api/runs/" + std::to_string(id))["run"]["status"], "aborted");
  EXPECT_TRUE(contains(s.event_messages(id), "abort request by Day Shift"));
}

}  // namespace serve_http_test
}  // namespace ats::station::serve

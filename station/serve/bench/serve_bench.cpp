// serve_bench.cpp — how fast an operator sees a run move, and what `ats serve` costs in
// memory, with 4 runs live (4 virtual rigs, scaled time) and 100 runs in history.
//
// Measured in one run:
//   live update   each run's JSON progress line → the same line arriving as an SSE
//                 event at a browser-side client (4 clients, one per run). The line's
//                 moment is when this bench, following the run's log file with inotify
//                 exactly as the supervisor does, sees it appended.
//                 Target p99 ≤ 250 ms (the supervisor's fallback poll; a screen that
//                 lags more than that feels stale). Baseline: one request/response
//                 round trip over the same HTTP stack (GET /favicon.ico → 204), p99.
//   memory        VmRSS (and VmHWM, the peak) of `ats serve` after loading the history
//                 page, every live run's snapshot and one device page, with 4 event
//                 streams open. Target ≤ 100 MB (a shop-floor PC runs a browser too).
//                 Baseline: an idle `ats serve` on an empty database, in the same run.
// ATS_BENCH_SERVE_S sets the measuring time (default 30 s).
#include "ats/db/repository.hpp"
#include "ats/db/sample_writer.hpp"
#include "ats/station/run/run_db.hpp"
#include "ats/station/serve/access_token.hpp"
#include "ats/station/serve/run_log.hpp"
#include "../tests/serve_station.hpp"

#include <sys/inotify.h>
#include <poll.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

namespace {

namespace fs = std::filesystem;
using namespace ats;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
namespace ss = station::serve::serve_station;

constexpr int kLiveRuns = 4;
constexpr int kHistoryRuns = 100;
constexpr double kTimeScale = 10.0;         // simulated s per wall s: a sample every 0.2 s wall per run
constexpr double kTargetLatencyMs = 250.0;
constexpr double kTargetMemoryMb = 100.0;
constexpr int kBaselineRequests = 200;

[[noreturn]] void die(const std::string& why) {
  std::fprintf(stderr, "serve_bench: %s\n", why.c_str());
  std::exit(3);
}

double ms_since(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5))];
}

/// VmRSS and VmHWM of a process, MB.
std::pair<double, double> memory_mb(pid_t pid) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  double rss = NAN, hwm = NAN;
  for (std::string line; std::getline(f, line);) {
    if (line.starts_with("VmRSS:")) rss = std::stod(line.substr(6)) / 1024.0;
    if (line.starts_with("VmHWM:")) hwm = std::stod(line.substr(6)) / 1024.0;
  }
  return {rss, hwm};
}

/// 100 finished runs of the ui-short plan, 400 samples each, with verdicts.
void write_history(const fs::path& db_path, const fs::path& plan_path) {
  auto loaded = station::load_plan(plan_path);
  if (!loaded.ok()) die("history plan: " + station::format_plan_error(loaded.errors.at(0)));
  const station::Plan& plan = *loaded.plan;
  auto db = db::Database::open(db_path);
  if (!db) die(db.error().message);
  db::WriterOptions wo;
  wo.max_batch_samples = 4096;
  wo.max_pending_samples = 1 << 16;
  auto w = db::SampleWriter::open(db_path, wo);
  if (!w) die(w.error().message);
  for (int r = 0; r < kHistoryRuns; ++r) {
    station::Plan p = plan;
    for (std::size_t i = 0; i < p.devices.size(); ++i) p.devices[i].serial = "H-" + std::to_string(r % 25) + "-" + std::to_string(i);
    auto ref = db::create_run(db.value(), {p.station_id, p.operator_name, p.path.string(), p.source_text, "", "", ""});
    if (!ref) die(ref.error().message);
    auto ids = station::register_run_devices(db.value(), ref.value().id, p);
    if (!ids) die(ids.error().message);
    std::int64_t seq = 0;
    for (int k = 0; k < 100; ++k) {
      for (std::size_t i = 0; i < ids.value().size(); ++i)
        for (double angle : {0.0, 180.0}) {
          db::Sample s;
          s.run_id = ref.value().id;
          s.device_id = ids.value()[i];
          s.seq = seq++;
          s.time_s = 2.0 * k;
          s.setpoint_c = s.air_temp_c = 20.0 + 0.02 * k;
          s.dut_temp_c = 20.0 + 0.02 * k;
          s.position_deg = angle;
          s.raw_value = angle == 0.0 ? 1.26 : -1.26;
          w.value()->push(s);
        }
      w.value()->push(db::ChamberLogEntry{ref.value().id, 2.0 * k, 20.0, 20.0 + 0.02 * k, 20.0});
    }
    for (const auto& d : p.devices)
      (void)db::add_event(db.value(), {ref.value().id, 200.0, db::EventKind::info,
                                       "verdict PASS  " + d.serial + "  completeness pass  temp_band pass", ""});
    (void)db::set_run_status(db.value(), ref.value().id, db::RunStatus::completed);
  }
  if (auto st = w.value()->close(); !st) die(st.error().message);
}

/// A progress line's identity: its run GUID and run time.
std::string key_of(const json& progress) {
  return station::serve::run_guid_of({station::serve::RunLineType::progress, progress}).value_or("") + "@" + std::to_string(progress.value("time_s", 0.0));
}

/// When each progress line was first seen in the runs' log files.
class LineClock {
 public:
  explicit LineClock(fs::path dir) : dir_(std::move(dir)) {
    fd_ = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    if (fd_ < 0 || ::inotify_add_watch(fd_, dir_.c_str(), IN_MODIFY | IN_CREATE) < 0) die("inotify on " + dir_.string());
    thread_ = std::thread([this] { loop(); });
  }
  ~LineClock() {
    stop_ = true;
    thread_.join();
    ::close(fd_);
  }
  std::optional<Clock::time_point> seen(const std::string& key) {
    std::lock_guard l(m_);
    auto it = seen_.find(key);
    return it == seen_.end() ? std::nullopt : std::optional(it->second);
  }

 private:
  void loop() {
    std::map<fs::path, station::serve::LogTail> tails;
    while (!stop_) {
      pollfd p{fd_, POLLIN, 0};
      (void)::poll(&p, 1, 50);
      char buf[4096];
      while (::read(fd_, buf, sizeof buf) > 0) {
      }
      const auto now = Clock::now();
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir_, ec))
        if (e.path().extension() == ".jsonl") tails.try_emplace(e.path(), e.path());
      for (auto& [path, tail] : tails)
        for (const auto& line : tail.read_new_lines()) {
          const json j = json::parse(line, nullptr, false);
          if (!j.is_object() || j.value("type", "") != "progress") continue;
          std::lock_guard l(m_);
          seen_.emplace(key_of(j), now);
        }
    }
  }
  fs::path dir_;
  int fd_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex m_;
  std::map<std::string, Clock::time_point> seen_;
  std::thread thread_;
};

}  // namespace

int main() {
  const double measure_s = std::getenv("ATS_BENCH_SERVE_S") ? std::atof(std::getenv("ATS_BENCH_SERVE_S")) : 30.0;
  test::TempDir dir("ats-serve-bench");

  // ---- baseline memory: an idle ats serve on an empty database ----------------------
  const fs::path plans = dir.path() / "plans";
  fs::create_directories(plans);
  test::write_file(plans / "empty.toml", test::read_file(test::fixture("fixtures/plans/ui-short.toml")));
  double idle_rss = NAN;
  {
    auto idle = ss::ServeProcess::start(dir.path() / "empty.db", plans);
    (void)idle.get("/api/status");
    (void)idle.get("/api/runs");
    idle_rss = memory_mb(idle.child->pid()).first;
  }
  fs::remove(plans / "empty.toml");

  // ---- 4 rigs, 100 runs of history, ats serve, 4 live runs -------------------------
  std::vector<ss::RigPlan> rigs;
  for (int i = 0; i < kLiveRuns; ++i) {
    const fs::path d = dir.path() / ("rig" + std::to_string(i));
    fs::create_directories(d);
    rigs.push_back(ss::start_rig_plan(d, plans, "chamber" + std::to_string(i) + ".toml", kTimeScale,
                                      "fixtures/plans/ui-short.toml", "/tmp/ats-rig-e2e", [](std::string& t) {
                                        test::replace_all(t, "duration_s = 30", "duration_s = 100000");  // stays live
                                      }));
  }
  const fs::path db_path = dir.path() / "ats.db";
  write_history(db_path, rigs[0].plan);
  auto serve = ss::ServeProcess::start(db_path, plans);
  LineClock lines(station::serve::state_dir_for(db_path) / "launches");
  std::vector<db::RowId> ids;
  for (int i = 0; i < kLiveRuns; ++i) {
    auto r = serve.post("/api/runs", ss::ServeProcess::start_body("chamber" + std::to_string(i) + ".toml",
                                                                  "L" + std::to_string(i) + "-A", "L" + std::to_string(i) + "-B"));
    if (!r || r->status != 201) die("start run " + std::to_string(i) + ": " + (r ? r->body : std::string("no reply")));
    ids.push_back(json::parse(r->body)["run_id"].get<db::RowId>());
  }

  // ---- one event stream per run, each progress event timed against its line --------
  std::mutex m;
  std::vector<double> latency_ms;
  std::atomic<bool> stop{false};
  std::vector<std::thread> readers;
  for (db::RowId id : ids)
    readers.emplace_back([&, id] {
      std::string buf;
      auto c = serve.client();
      (void)c.Get(("/api/runs/" + std::to_string(id) + "/stream").c_str(), [&](const char* data, size_t n) {
        const auto arrived = Clock::now();
        buf.append(data, n);
        for (auto end = buf.find("\n\n"); end != std::string::npos; end = buf.find("\n\n")) {
          const std::string frame = buf.substr(0, end);
          buf.erase(0, end + 2);
          if (!frame.starts_with("event: progress\ndata: ")) continue;
          const json j = json::parse(frame.substr(22), nullptr, false);
          // The line was written before the event left the server; allow its tail to catch up.
          std::optional<Clock::time_point> at;
          for (int i = 0; i < 100 && !(at = lines.seen(key_of(j))); ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
          if (!at) continue;
          std::lock_guard l(m);
          latency_ms.push_back(std::max(0.0, ms_since(*at, arrived)));
        }
        return !stop.load();
      });
    });
  std::this_thread::sleep_for(std::chrono::duration<double>(measure_s));

  // ---- memory with everything loaded ------------------------------------------------
  (void)serve.get("/api/runs?limit=200");
  for (db::RowId id : ids) (void)serve.get("/api/runs/" + std::to_string(id));
  (void)serve.get("/api/devices/H-0-0");
  const auto [rss, hwm] = memory_mb(serve.child->pid());
  std::vector<double> rtt_ms;
  for (int i = 0; i < kBaselineRequests; ++i) {
    auto c = serve.client();
    const auto t = Clock::now();
    auto r = c.Get("/favicon.ico");
    if (r) rtt_ms.push_back(ms_since(t, Clock::now()));
  }

  // ---- end: abort the runs (they would hold forever), close the streams --------------
  for (db::RowId id : ids) (void)serve.post("/api/runs/" + std::to_string(id) + "/abort", {{"by", "serve_bench"}});
  for (int i = 0; i < 300 && !serve.get("/api/live")["runs"].empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop = true;
  for (auto& t : readers) t.join();

  const double p50 = percentile(latency_ms, 0.50), p99 = percentile(latency_ms, 0.99), base99 = percentile(rtt_ms, 0.99);
  std::printf("serve: live update, run JSON line -> browser SSE event: p50 %.2f ms, p99 %.2f ms over %zu events of %d runs "
              "(target p99 <= %.0f ms: %s)\n",
              p50, p99, latency_ms.size(), kLiveRuns, kTargetLatencyMs, p99 <= kTargetLatencyMs ? "met" : "NOT met");
  std::printf("serve: baseline loopback request GET /favicon.ico p99 %.2f ms; live update p99 = %.2f x the baseline\n", base99,
              p99 / base99);
  std::printf("serve: memory with %d runs live and %d in history: RSS %.1f MB, peak %.1f MB (target <= %.0f MB: %s)\n",
              kLiveRuns, kHistoryRuns, rss, hwm, kTargetMemoryMb, hwm <= kTargetMemoryMb ? "met" : "NOT met");
  std::printf("serve: baseline idle ats serve on an empty database: RSS %.1f MB; loaded = %.2f x the baseline\n", idle_rss,
              rss / idle_rss);
  return 0;
}

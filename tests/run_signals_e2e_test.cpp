// End-to-end: operator signals that reach `ats run` before its run engine exists
// (while it opens the store and connects the chamber). ats serve sends an abort
// right after it starts a run; before, such a signal met the default action and
// killed the station without a word, the run left "running" for recovery.
//
// The chamber connection goes through a TCP relay in this test that holds the
// station's first connection until the test has sent its signal, so the signal
// arrives during the connect, every time.
#include "ats/db/repository.hpp"
#include "ats/station/rig/rig.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/run_store.hpp"
#include "ats/test/temp_dir.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>
#include <utility>
#include <vector>

namespace fs = std::filesystem;
using namespace ats;

namespace run_signals_e2e {

constexpr int kRunTimeout_s = 240;       // wall time one `ats run` may take here
constexpr int kAcceptTimeout_ms = 30000;  // the station connects within this (it starts in ms)

/// A TCP relay on 127.0.0.1 to `target_port`: holds the first connection until
/// release(), then relays it and every later connection (the station opens more
/// than one: the clock probe has its own) both ways.
class HeldRelay {
 public:
  explicit HeldRelay(int target_port) : target_port_(target_port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a = loopback(0);
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 8) != 0)
      throw std::runtime_error("relay: bind/listen failed");
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
  }
  ~HeldRelay() {
    stop_ = true;
    if (pump_.joinable()) pump_.join();
    ::close(listen_fd_);
    for (auto [a, b] : pairs_) {
      ::close(a);
      if (b >= 0) ::close(b);
    }
  }
  int port() const { return port_; }

  /// Waits for the station's first connection and holds it; true when it came.
  bool accept_one() {
    pollfd p{listen_fd_, POLLIN, 0};
    if (::poll(&p, 1, kAcceptTimeout_ms) != 1) return false;
    const int fd = ::accept(listen_fd_, nullptr, nullptr);
    if (fd < 0) return false;
    pairs_.push_back({fd, -1});
    return true;
  }
  /// Relays the held connection and every later one from now on.
  void release() {
    for (auto& [client, target] : pairs_) target = connect_target();
    pump_ = std::thread([this] { pump(); });
  }

 private:
  static sockaddr_in loopback(int port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    return a;
  }
  int connect_target() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a = loopback(target_port_);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0)
      throw std::runtime_error("relay: cannot reach the rig's chamber");
    return fd;
  }
  void pump() {
    char buf[4096];
    while (!stop_) {
      std::vector<pollfd> p{{listen_fd_, POLLIN, 0}};
      for (auto [a, b] : pairs_) {
        p.push_back({a, POLLIN, 0});
        p.push_back({b, POLLIN, 0});
      }
      if (::poll(p.data(), p.size(), 100) <= 0) continue;
      std::vector<std::pair<int, int>> open;
      for (std::size_t k = 0; k < (p.size() - 1) / 2; ++k) {  // the pairs polled above
        bool closed = false;
        for (std::size_t side = 0; side < 2 && !closed; ++side) {
          const pollfd& from = p[1 + 2 * k + side];
          if (!(from.revents & (POLLIN | POLLHUP | POLLERR))) continue;
          const int to = p[1 + 2 * k + (1 - side)].fd;
          const ssize_t n = ::read(from.fd, buf, sizeof buf);
          closed = n <= 0 || ::write(to, buf, static_cast<std::size_t>(n)) != n;
        }
        if (closed) {  // one side closed: the connection ends on both
          ::close(pairs_[k].first);
          ::close(pairs_[k].second);
        } else {
          open.push_back(pairs_[k]);
        }
      }
      if (p[0].revents & POLLIN) {  // a new connection: relayed from the next poll on
        const int fd = ::accept(listen_fd_, nullptr, nullptr);
        if (fd >= 0) open.push_back({fd, connect_target()});
      }
      pairs_ = std::move(open);
    }
  }
  int target_port_;
  int listen_fd_ = -1, port_ = 0;
  std::vector<std::pair<int, int>> pairs_;  // (station side, rig side); only the pump changes it once started
  std::atomic<bool> stop_{false};
  std::thread pump_;
};

/// The e2e plan with a chamber reply timeout that outlasts the relay's hold.
fs::path write_plan(const fs::path& dir) {
  return test::place_plan(dir, "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e", [](std::string& t) {
    if (test::replace_all(t, "response_timeout_ms = 100", "response_timeout_ms = 5000") != 1)
      throw std::runtime_error("e2e-short.toml: no response_timeout_ms = 100 to lengthen");
  });
}

struct Station {
  test::TempDir dir{"ats-signals"};
  fs::path plan = write_plan(dir.path());
  std::unique_ptr<station::VirtualRig> rig = test::start_rig(plan);
  fs::path db = dir / "ats.db";
};

test::Child spawn_run(const Station& s, int chamber_port) {
  test::SpawnOptions o;
  o.merge_stderr = true;
  return test::Child::spawn_ats({"run", s.plan.string(), "--db", s.db.string(), "--json", "--chamber",
                                 "tcp://127.0.0.1:" + std::to_string(chamber_port) + " unit 1"},
                                o);
}

TEST(RunSignals, AnAbortSentWhileTheStationConnectsAbortsTheRunCleanlyOnceItStarts) {
  Station s;
  ASSERT_TRUE(s.rig);
  HeldRelay relay(s.rig->endpoints().chamber_port);
  test::Child run = spawn_run(s, relay.port());
  ASSERT_TRUE(relay.accept_one()) << run.stdout_text();
  run.signal(SIGINT);  // the station waits for the chamber's first reply: no engine yet
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_TRUE(run.running()) << "a signal before the run started must not kill the station\n" << run.stdout_text();
  relay.release();
  const int code = run.wait(std::chrono::seconds(kRunTimeout_s));
  const std::string out = run.stdout_text();
  EXPECT_GE(code, 0) << "ended by its own exit, not by the signal\n" << out;
  EXPECT_NE(out.find("stop requested before the run started"), std::string::npos) << out;
  EXPECT_NE(out.find("\"status\":\"aborted\""), std::string::npos) << out;
  const test::StoredRun stored = test::read_stored_run(s.db);
  EXPECT_EQ(stored.run.status, db::RunStatus::aborted) << stored.event_dump();
}

TEST(RunSignals, ASecondStopSignalBeforeTheRunStartedQuitsAtOnce) {
  Station s;
  ASSERT_TRUE(s.rig);
  HeldRelay relay(s.rig->endpoints().chamber_port);  // never released: a chamber that does not answer
  test::Child run = spawn_run(s, relay.port());
  ASSERT_TRUE(relay.accept_one()) << run.stdout_text();
  run.signal(SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  run.signal(SIGINT);
  EXPECT_EQ(run.wait(std::chrono::seconds(10)), -SIGINT) << run.stdout_text();
}

}  // namespace run_signals_e2e

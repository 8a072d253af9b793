// open_station_links() opens the chamber with the plan's link settings — all of
// them, byte_timeout_ms included. A proxy between the station and the rig's
// Modbus server pauses inside every reply (one byte, a pause, the rest): a link
// that waits the plan's byte_timeout_ms between two bytes gets every reply; one
// that waits the default 100 ms times out and the chamber never connects.
#include "ats/station/run/run_session.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/test/rig.hpp"
#include "ats/test/temp_dir.hpp"
#include "ats/test/text_edit.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <chrono>
#include <thread>
#include <utility>
#include <vector>

namespace ats::station::run_session_test {
namespace {

/// Pause inside each reply: half again the default byte timeout (100 ms; a sleep only
/// runs longer, never shorter), well under the plan's (2000 ms), so only a link
/// using the plan's value waits it out.
constexpr int kReplyGapMs = 150;

/// TCP proxy on a free port to 127.0.0.1:`upstream_port`: requests pass
/// unchanged; each reply's first byte goes at once, the rest kReplyGapMs later.
class PausingProxy {
 public:
  explicit PausingProxy(int upstream_port) : upstream_port_(upstream_port) {
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 || ::listen(listen_fd_, 4) != 0)
      throw std::runtime_error("proxy: bind/listen failed");
    socklen_t len = sizeof a;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&a), &len);
    port_ = ntohs(a.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~PausingProxy() {
    stop_ = true;
    thread_.join();
    for (auto [client, upstream] : pairs_) ::close(client), ::close(upstream);
    ::close(listen_fd_);
  }
  int port() const { return port_; }

 private:
  int connect_upstream() const {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<std::uint16_t>(upstream_port_));
    if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return ::close(fd), -1;
    return fd;
  }
  void serve() {
    char buf[512];
    while (!stop_) {
      std::vector<pollfd> fds{{listen_fd_, POLLIN, 0}};
      for (auto [client, upstream] : pairs_) fds.push_back({client, POLLIN, 0}), fds.push_back({upstream, POLLIN, 0});
      if (::poll(fds.data(), fds.size(), 50) <= 0) continue;
      if (fds[0].revents & POLLIN) {
        const int client = ::accept(listen_fd_, nullptr, nullptr);
        const int upstream = client >= 0 ? connect_upstream() : -1;
        if (upstream >= 0) pairs_.emplace_back(client, upstream);
        else if (client >= 0) ::close(client);
      }
      const std::size_t polled = (fds.size() - 1) / 2;  // pairs accepted above have no entry yet
      for (std::size_t i = 0; i < polled; ++i) {
        const auto [client, upstream] = pairs_[i];
        if (fds[1 + 2 * i].revents & POLLIN) {
          const ssize_t n = ::recv(client, buf, sizeof buf, 0);
          if (n > 0) ::send(upstream, buf, static_cast<std::size_t>(n), MSG_NOSIGNAL);
        }
        if (fds[2 + 2 * i].revents & POLLIN) {
          const ssize_t n = ::recv(upstream, buf, sizeof buf, 0);
          if (n > 0) {
            ::send(client, buf, 1, MSG_NOSIGNAL);
            std::this_thread::sleep_for(std::chrono::milliseconds(kReplyGapMs));
            if (n > 1) ::send(client, buf + 1, static_cast<std::size_t>(n - 1), MSG_NOSIGNAL);
          }
        }
      }
    }
  }

  int upstream_port_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::vector<std::pair<int, int>> pairs_;  ///< {client, upstream}, touched by the server thread only until join
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

TEST(OpenStationLinks, TheChamberLinkWaitsThePlansByteTimeoutBetweenTwoBytesOfAReply) {
  test::TempDir dir("ats-run-session");
  const auto plan_path = test::place_plan(dir.path(), "fixtures/plans/e2e-short.toml", "/tmp/ats-rig-e2e",
                                          [](std::string& text) {
                                            text = test::replace_once(text, "backoff_ms = 10", "backoff_ms = 10\nbyte_timeout_ms = 2000");
                                          });
  auto loaded = load_plan(plan_path);
  ASSERT_TRUE(loaded.ok()) << format_plan_error(loaded.errors.at(0));
  ASSERT_EQ(loaded.plan->chamber.byte_timeout_ms, 2000);
  auto rig = test::start_rig(plan_path);
  ASSERT_TRUE(rig);
  PausingProxy proxy(rig->endpoints().chamber_port);

  StationLinks links;
  auto st = open_station_links(*loaded.plan, ClockChoice::real, thermal::ModbusEndpoint::tcp("127.0.0.1", proxy.port()), links);
  ASSERT_TRUE(st) << st.error().message;
  EXPECT_TRUE(links.chamber->read()) << "a reading through the pausing proxy";
}

}  // namespace
}  // namespace ats::station::run_session_test

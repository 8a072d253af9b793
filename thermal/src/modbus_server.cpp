// modbus_server.cpp — ChamberModbusServer lifecycle, transport loops, time ticks and faults.
#include "modbus_server_impl.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/select.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace ats::thermal {

namespace {
constexpr int kPollInterval_us = 10000;    // wall period of the loop: stop latency and scaled-time tick
constexpr int kServerByteTimeout_us = 100000;  // gap allowed inside one request
constexpr int kListenBacklog = 8;
}  // namespace

ChamberModbusServer::ChamberModbusServer(SimulatedController& model, RegisterMap map,
                                         ModbusServerConfig config)
    : model_(model), impl_(std::make_unique<Impl>(model, std::move(map), std::move(config))) {}

ChamberModbusServer::~ChamberModbusServer() { stop(); }

ModbusEndpoint ChamberModbusServer::endpoint() const {
  std::lock_guard lock(mutex_);
  return impl_->actual;
}

Status ChamberModbusServer::start() {
  if (running()) return {};
  Impl& s = *impl_;
  const auto& ep = s.config.endpoint;
  const std::string where = "simulator server " + ep.to_string();
  auto fatal = [&](const std::string& what) { return thermal::fatal(where + ": " + what); };
  if (!(s.config.time_scale > 0.0)) return fatal("time_scale: expected > 0");
  if (!(s.config.max_step_s > 0.0)) return fatal("max_step_s: expected > 0");
  if (ep.unit_id < 1 || ep.unit_id > 247) return fatal("unit id: expected 1..247");
  if (!s.mapping) return fatal("cannot allocate the register image");
  const bool tcp = ep.transport == ModbusEndpoint::Transport::tcp;
  s.ctx = tcp ? modbus_new_tcp(ep.host.c_str(), ep.port)
              : modbus_new_rtu(ep.device.c_str(), ep.baud, ep.parity, ep.data_bits, ep.stop_bits);
  if (!s.ctx) return fatal(std::string(modbus_strerror(errno)) + " (invalid endpoint settings)");
  modbus_set_slave(s.ctx, ep.unit_id);
  modbus_set_byte_timeout(s.ctx, 0, kServerByteTimeout_us);
  s.header_length = modbus_get_header_length(s.ctx);
  s.actual = ep;
  if (tcp) {
    s.listen_fd = modbus_tcp_listen(s.ctx, kListenBacklog);
    if (s.listen_fd == -1) {
      const int e = errno;
      modbus_free(s.ctx);
      s.ctx = nullptr;
      return fatal(std::string("listen: ") + modbus_strerror(e));
    }
    sockaddr_in addr{};
    socklen_t len = sizeof addr;
    if (getsockname(s.listen_fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0)
      s.actual.port = ntohs(addr.sin_port);
  } else if (modbus_connect(s.ctx) == -1) {
    const int e = errno;
    modbus_free(s.ctx);
    s.ctx = nullptr;
    return fatal(std::string("open: ") + modbus_strerror(e));
  }
  s.stats = ServerStats{};
  s.last_tick = Impl::WallClock::now();
  stop_requested_ = false;
  thread_ = std::thread([this, tcp] { tcp ? run_tcp() : run_rtu(); });
  return {};
}

void ChamberModbusServer::stop() {
  if (!thread_.joinable()) return;
  stop_requested_ = true;
  thread_.join();
  Impl& s = *impl_;
  for (int fd : s.clients) ::close(fd);
  s.clients.clear();
  if (s.listen_fd != -1) ::close(s.listen_fd);
  s.listen_fd = -1;
  if (s.ctx) {
    if (s.config.endpoint.transport == ModbusEndpoint::Transport::rtu) modbus_close(s.ctx);
    modbus_free(s.ctx);
  }
  s.ctx = nullptr;
}

// Advance simulated time by wall dt · scale in scaled mode; remember the tick either way.
void ChamberModbusServer::tick() {
  std::lock_guard lock(mutex_);
  Impl& s = *impl_;
  const auto now = Impl::WallClock::now();
  const double wall_dt_s = std::chrono::duration<double>(now - s.last_tick).count();
  s.last_tick = now;
  if (s.mode == SimTimeMode::scaled && wall_dt_s > 0.0) s.advance(wall_dt_s * s.time_scale);
}

// One received request: silence, verdict, faults, reply.
void ChamberModbusServer::serve(const std::uint8_t* req, int len) {
  std::lock_guard lock(mutex_);
  Impl& s = *impl_;
  if (s.silent(Impl::WallClock::now()) || (s.sim_silent() && !s.addresses_control_block(req, len))) {
    ++s.stats.ignored_silent;
    return;
  }
  ++s.stats.requests;
  const Verdict v = s.process(req, len);
  if (!v.control_block) {
    std::uniform_real_distribution<double> pct(0.0, 100.0);
    if (s.drop_percent > 0.0 && pct(s.rng) < s.drop_percent) {
      ++s.stats.dropped;
      return;
    }
    if (s.corrupt_percent > 0.0 && pct(s.rng) < s.corrupt_percent) {
      const bool rtu = s.config.endpoint.transport == ModbusEndpoint::Transport::rtu;
      const auto frame = corrupt_reply_frame(rtu, req, s.header_length, v, s.mapping);
      const ssize_t n = ::write(modbus_get_socket(s.ctx), frame.data(), frame.size());
      (void)n;  // a failed write looks like a dropped reply to the client: acceptable for a fault
      ++s.stats.corrupted;
      return;
    }
  }
  if (v.exception_code != 0) {
    modbus_reply_exception(s.ctx, req, static_cast<unsigned>(v.exception_code));
    ++s.stats.exceptions;
  } else {
    modbus_reply(s.ctx, req, len, s.mapping);
    ++s.stats.replies;
  }
}

void ChamberModbusServer::run_tcp() {
  Impl& s = *impl_;
  std::uint8_t query[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!stop_requested_) {
    fd_set rd;
    FD_ZERO(&rd);
    FD_SET(s.listen_fd, &rd);
    int max_fd = s.listen_fd;
    for (int fd : s.clients) {
      FD_SET(fd, &rd);
      max_fd = std::max(max_fd, fd);
    }
    timeval tv{0, kPollInterval_us};
    const int n = select(max_fd + 1, &rd, nullptr, nullptr, &tv);
    tick();
    if (n <= 0) continue;
    if (FD_ISSET(s.listen_fd, &rd)) {
      const int fd = ::accept(s.listen_fd, nullptr, nullptr);
      if (fd >= 0) s.clients.push_back(fd);
    }
    for (auto it = s.clients.begin(); it != s.clients.end();) {
      if (!FD_ISSET(*it, &rd)) {
        ++it;
        continue;
      }
      modbus_set_socket(s.ctx, *it);
      const int rc = modbus_receive(s.ctx, query);
      if (rc > 0) serve(query, rc);
      if (rc == -1) {  // peer closed or broken request: drop this connection
        ::close(*it);
        it = s.clients.erase(it);
      } else {
        ++it;
      }
    }
  }
  modbus_set_socket(s.ctx, -1);
}

void ChamberModbusServer::run_rtu() {
  Impl& s = *impl_;
  std::uint8_t query[MODBUS_RTU_MAX_ADU_LENGTH];
  const int fd = modbus_get_socket(s.ctx);
  while (!stop_requested_) {
    fd_set rd;
    FD_ZERO(&rd);
    FD_SET(fd, &rd);
    timeval tv{0, kPollInterval_us};
    const int n = select(fd + 1, &rd, nullptr, nullptr, &tv);
    tick();
    if (n <= 0) continue;
    const int rc = modbus_receive(s.ctx, query);  // 0: addressed to another unit
    if (rc > 0) serve(query, rc);
    if (rc == -1) modbus_flush(s.ctx);  // bad CRC / partial frame: resynchronise
  }
}

void ChamberModbusServer::advance_sim_time_s(double dt_s) {
  std::lock_guard lock(mutex_);
  if (dt_s > 0.0) impl_->advance(dt_s);
}

double ChamberModbusServer::sim_time_s() const {
  std::lock_guard lock(mutex_);
  return model_.sim_time_s();
}

void ChamberModbusServer::set_time_mode(SimTimeMode mode, double time_scale) {
  std::lock_guard lock(mutex_);
  impl_->mode = mode;
  if (time_scale > 0.0) impl_->time_scale = time_scale;
  impl_->last_tick = Impl::WallClock::now();
}

SimTimeMode ChamberModbusServer::time_mode() const {
  std::lock_guard lock(mutex_);
  return impl_->mode;
}

void ChamberModbusServer::set_drop_reply_percent(double percent) {
  std::lock_guard lock(mutex_);
  impl_->drop_percent = std::clamp(percent, 0.0, 100.0);
}

void ChamberModbusServer::set_corrupt_reply_percent(double percent) {
  std::lock_guard lock(mutex_);
  impl_->corrupt_percent = std::clamp(percent, 0.0, 100.0);
}

void ChamberModbusServer::go_silent_for_s(double wall_s) {
  std::lock_guard lock(mutex_);
  impl_->silent_until = Impl::WallClock::now() +
                        std::chrono::duration_cast<Impl::WallClock::duration>(
                            std::chrono::duration<double>(std::max(0.0, wall_s)));
}

void ChamberModbusServer::silence_until_sim_s(double sim_s) {
  std::lock_guard lock(mutex_);
  impl_->silent_until_sim_s = sim_s > model_.sim_time_s() ? sim_s : 0.0;
}

double ChamberModbusServer::silent_until_sim_s() const {
  std::lock_guard lock(mutex_);
  return impl_->sim_silent() ? impl_->silent_until_sim_s : 0.0;
}

void ChamberModbusServer::raise_alarm_bits(std::uint32_t bits) {
  std::lock_guard lock(mutex_);
  model_.set_alarm_bits(model_.alarm_bits() | bits);
}

void ChamberModbusServer::clear_alarm_bits(std::uint32_t bits) {
  std::lock_guard lock(mutex_);
  model_.set_alarm_bits(model_.alarm_bits() & ~bits);
}

void ChamberModbusServer::set_word_order_swapped(bool swapped) {
  std::lock_guard lock(mutex_);
  impl_->word_order_swapped = swapped;
}

void ChamberModbusServer::set_panel(int panel) {
  std::lock_guard lock(mutex_);
  impl_->set_panel(panel);
}

ServerStats ChamberModbusServer::stats() const {
  std::lock_guard lock(mutex_);
  return impl_->stats;
}

}  // namespace ats::thermal

// sim_positioner_server.cpp — rotary table simulator (command set: positioner.hpp).
#include "ats/station/rig/sim_positioner_server.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ats::station {

using thermal::Status;

SimPositionerServer::SimPositionerServer(const thermal::Clock& clock, SimPositionerOptions options)
    : clock_(clock), options_(std::move(options)), from_deg_(options_.start_angle_deg), to_deg_(options_.start_angle_deg) {
  move_start_s_ = -std::numeric_limits<double>::infinity();  // at rest since forever
}

Status SimPositionerServer::start() {
  return server_.start(options_.link_path, [this](const std::string& line) { handle(line); });
}

void SimPositionerServer::stop() { server_.stop(); }

void SimPositionerServer::inject_fault(PositionerFault fault) {
  std::lock_guard lock(mutex_);
  if (fault == PositionerFault::stall) stall_next_move_ = true;
  else query_faults_.push_back(fault);
}

double SimPositionerServer::angle_at(double t_s) const {
  const double span = to_deg_ - from_deg_;
  double travel = std::abs(span);
  if (stalled_) travel /= 2;
  const double moved = std::isinf(move_start_s_) ? travel : std::min(travel, options_.rate_deg_per_s * (t_s - move_start_s_));
  return from_deg_ + (span >= 0 ? 1.0 : -1.0) * std::max(0.0, moved);
}

bool SimPositionerServer::settled_at(double t_s) const {
  if (stalled_) return false;
  if (std::isinf(move_start_s_)) return true;
  const double arrive_s = move_start_s_ + std::abs(to_deg_ - from_deg_) / options_.rate_deg_per_s;
  return t_s >= arrive_s + options_.settle_s;
}

double SimPositionerServer::angle_deg_now() const {
  std::lock_guard lock(mutex_);
  return angle_at(clock_.now_s());
}

bool SimPositionerServer::settled_now() const {
  std::lock_guard lock(mutex_);
  return settled_at(clock_.now_s());
}

void SimPositionerServer::reply_query(const std::string& text) {
  std::optional<PositionerFault> fault;
  {
    std::lock_guard lock(mutex_);
    if (!query_faults_.empty()) {
      fault = query_faults_.front();
      query_faults_.pop_front();
    }
  }
  if (fault == PositionerFault::no_reply) return;
  server_.reply(fault == PositionerFault::garbage_reply ? std::string("\x15#@!GARBAGE") : text);
}

void SimPositionerServer::handle(const std::string& line) {
  const auto c = scpi::parse_command(line);
  if (c.header.empty()) return;
  using scpi::header_matches;
  const double now_s = clock_.now_s();
  if (c.query && header_matches(c.header, "*IDN")) {
    reply_query(options_.identity);
  } else if (c.query && header_matches(c.header, "SYSTem:ERRor[:NEXT]")) {
    scpi::QueueError e{0, "No error"};
    {
      std::lock_guard lock(mutex_);
      if (!errors_.empty()) {
        e = errors_.front();
        errors_.pop_front();
      }
    }
    reply_query(scpi::format_queue_error(e));
  } else if (!c.query && header_matches(c.header, "*CLS")) {
    std::lock_guard lock(mutex_);
    errors_.clear();
  } else if (!c.query && header_matches(c.header, "POSition:MOVE")) {
    std::lock_guard lock(mutex_);
    const auto target = scpi::parse_number(c.args);
    if (!target) {
      errors_.push_back({-224, "Illegal parameter value"});
    } else if (*target < options_.min_angle_deg || *target > options_.max_angle_deg) {
      errors_.push_back({-222, "Data out of range"});
    } else {
      from_deg_ = angle_at(now_s);
      to_deg_ = *target;
      move_start_s_ = now_s;
      stalled_ = stall_next_move_;
      stall_next_move_ = false;
    }
  } else if (!c.query && header_matches(c.header, "POSition:STOP")) {
    std::lock_guard lock(mutex_);
    from_deg_ = to_deg_ = angle_at(now_s);
    stalled_ = false;
    move_start_s_ = now_s;
  } else if (c.query && header_matches(c.header, "POSition:ANGLe")) {
    double angle = 0;
    {
      std::lock_guard lock(mutex_);
      angle = angle_at(now_s);
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.4f", angle);
    reply_query(buf);
  } else if (c.query && header_matches(c.header, "POSition:SETTled")) {
    bool s = false;
    {
      std::lock_guard lock(mutex_);
      s = settled_at(now_s);
    }
    reply_query(s ? "1" : "0");
  } else if (c.query && header_matches(c.header, "POSition:TARGet")) {
    double target = 0;
    {
      std::lock_guard lock(mutex_);
      target = to_deg_;
    }
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.4f", target);
    reply_query(buf);
  } else {
    std::lock_guard lock(mutex_);
    errors_.push_back({-113, "Undefined header"});
  }
}

}  // namespace ats::station

// positioner.cpp — SCPI positioner driver (over a LineLink) and the settle-wait policy.
#include "ats/station/instruments/positioner.hpp"

#include "ats/station/instruments/scpi.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace ats::station {

using thermal::Error;
using thermal::Result;
using thermal::Status;
using thermal::fatal;
using thermal::retryable;

AxisInputs gravity_at_angle(double angle_deg) {
  const double theta = angle_deg * std::numbers::pi / 180.0;
  return {std::cos(theta), std::sin(theta), 0.0};
}

Status wait_until_settled(Positioner& positioner, thermal::Clock& clock, double target_deg, double tolerance_deg,
                          double timeout_s, double poll_interval_s) {
  const double start_s = clock.now_s();
  for (long k = 0;; ++k) {
    auto s = positioner.settled();
    if (!s) return std::unexpected(s.error());
    if (s.value()) break;
    const double next_s = start_s + static_cast<double>(k + 1) * poll_interval_s;
    if (next_s - start_s > timeout_s) {
      return retryable("positioner " + positioner.endpoint() + ": not settled at " +
                           std::to_string(target_deg) + " deg within " + std::to_string(timeout_s) + " s");
    }
    clock.wait_until_s(next_s);
  }
  auto angle = positioner.angle_deg();
  if (!angle) return std::unexpected(angle.error());
  if (std::abs(angle.value() - target_deg) > tolerance_deg) {
    return fatal("positioner " + positioner.endpoint() + ": settled at " +
                     std::to_string(angle.value()) + " deg, target " + std::to_string(target_deg) +
                     " deg (tolerance " + std::to_string(tolerance_deg) + " deg)");
  }
  return {};
}

ScpiPositioner::ScpiPositioner(ScpiPositionerOptions options) : options_(std::move(options)) {}

std::string ScpiPositioner::endpoint() const { return "scpi:" + describe_endpoint(options_.device, options_.serial); }

Status ScpiPositioner::connect() {
  if (auto s = open_line_link(link_, options_.device, options_.serial, "positioner"); !s) return s;
  auto id = query("*IDN?");
  if (!id) {
    link_->close();
    return std::unexpected(id.error());
  }
  if (auto s = scpi::check_identity("positioner", endpoint(), id.value()); !s) {
    link_->close();
    return s;
  }
  identity_ = id.value();
  return {};
}

void ScpiPositioner::disconnect() {
  if (link_) link_->close();
}

Status ScpiPositioner::send(const std::string& command) {
  if (!link_) return fatal("positioner " + endpoint() + ": " + command + ": not connected");
  auto s = link_->write_line(command, options_.reply_timeout_ms);
  if (!s) return std::unexpected(Error{s.error().kind, "positioner " + endpoint() + ": " + command + ": " + s.error().message});
  return s;
}

Result<std::string> ScpiPositioner::query(const std::string& command) {
  if (link_) link_->discard_input();
  if (auto s = send(command); !s) return std::unexpected(s.error());
  auto line = link_->read_line(options_.reply_timeout_ms);
  if (!line) return std::unexpected(Error{line.error().kind, "positioner " + endpoint() + ": " + command + ": " + line.error().message});
  return line;
}

Status ScpiPositioner::send_checked(const std::string& command) {
  if (auto s = send(command); !s) return s;
  auto reply = query("SYST:ERR?");
  if (!reply) return std::unexpected(reply.error());
  const auto e = scpi::parse_queue_error(reply.value());
  if (!e) return scpi::unexpected_reply("positioner", endpoint(), "SYST:ERR?", reply.value(), "is not code,\"text\"");
  if (e->code != 0) {
    return fatal("positioner " + endpoint() + ": " + command + " refused: " + scpi::format_queue_error(*e));
  }
  return {};
}

Status ScpiPositioner::move_to_deg(double angle_deg) {
  if (!(angle_deg >= options_.min_angle_deg && angle_deg <= options_.max_angle_deg)) {
    return fatal("positioner " + endpoint() + ": angle " + std::to_string(angle_deg) +
                     " deg outside travel " + std::to_string(options_.min_angle_deg) + " to " +
                     std::to_string(options_.max_angle_deg) + " deg");
  }
  char cmd[64];
  std::snprintf(cmd, sizeof cmd, "POS:MOVE %.4f", angle_deg);
  return send_checked(cmd);
}

Result<double> ScpiPositioner::angle_deg() {
  auto reply = query("POS:ANGL?");
  if (!reply) return std::unexpected(reply.error());
  const auto v = scpi::parse_number(reply.value());
  if (!v) return scpi::unexpected_reply("positioner", endpoint(), "POS:ANGL?", reply.value(), "is not a number");
  return *v;
}

Result<bool> ScpiPositioner::settled() {
  auto reply = query("POS:SETT?");
  if (!reply) return std::unexpected(reply.error());
  if (reply.value() == "1") return true;
  if (reply.value() == "0") return false;
  return scpi::unexpected_reply("positioner", endpoint(), "POS:SETT?", reply.value(), "is not 0 or 1");
}

Status ScpiPositioner::stop() { return send_checked("POS:STOP"); }

Status ScpiPositioner::reconnect() {
  disconnect();
  return connect();
}

}  // namespace ats::station

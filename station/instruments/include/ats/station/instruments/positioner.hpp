// positioner.hpp — rotary table / dividing head that sets a device's orientation.
//
// The table turns the fixture in the vertical plane; at angle θ (degrees) the
// device axes see gravity as
//     a_i = cos θ,  a_p = sin θ,  a_o = 0      (g)
// so 0° / 180° give ±1 g on the input axis and 0/90/180/270° a 4-point tumble.
//
// Command set (SCPI style, '\n' framing, over a serial line or TCP;
// docs/instruments.md "Positioner protocol"):
//     *IDN?            identity "maker,model,serial,firmware"
//     POS:MOVE <deg>   start a move to an absolute angle (no reply)
//     POS:ANGL?        current angle, deg, e.g. "+179.9990"
//     POS:SETT?        "1" when at the target and settled, else "0"
//     POS:STOP         stop where it is (no reply)
//     SYST:ERR?        error queue, e.g. "-222,\"Data out of range\""
#pragma once

#include "ats/station/instruments/line_link.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/error.hpp"

#include <memory>
#include <string>

namespace ats::station {

/// Gravity components on the device axes at table angle θ, in g.
struct AxisInputs {
  double a_i_g = 0;
  double a_p_g = 0;
  double a_o_g = 0;
};
/// a_i = cos θ, a_p = sin θ, a_o = 0 (θ in degrees).
AxisInputs gravity_at_angle(double angle_deg);

class Positioner {
 public:
  Positioner() = default;
  Positioner(const Positioner&) = delete;             // owns a hardware link
  Positioner& operator=(const Positioner&) = delete;  // owns a hardware link
  virtual ~Positioner() = default;

  /// Start a move to `angle_deg` (absolute). Returns once the table has
  /// accepted the command. Fails fatal when the table refuses it (error queue
  /// not empty, e.g. beyond its travel), retryable on link timeouts.
  [[nodiscard]] virtual thermal::Status move_to_deg(double angle_deg) = 0;
  /// Current angle, degrees. Fails retryable on timeout or an unparsable reply (raw text kept).
  [[nodiscard]] virtual thermal::Result<double> angle_deg() = 0;
  /// True when the last move has ended and the table has settled.
  [[nodiscard]] virtual thermal::Result<bool> settled() = 0;
  /// Stop the motion where it is.
  [[nodiscard]] virtual thermal::Status stop() = 0;
  /// Close the link and open it again at the same endpoint, then identify
  /// (`*IDN?`). Fails like connecting did (the link is left closed).
  /// Transport-neutral: the caller does not know what the link is.
  [[nodiscard]] virtual thermal::Status reconnect() = 0;
  virtual std::string endpoint() const = 0;
};

/// Explicit waiting policy: poll settled() every `poll_interval_s` on `clock`
/// until it is true, then check that the angle is within `tolerance_deg` of
/// `target_deg`. Fails retryable when not settled within `timeout_s` (clock
/// seconds), fatal when settled at the wrong angle; passes on the positioner's errors.
[[nodiscard]] thermal::Status wait_until_settled(Positioner& positioner, thermal::Clock& clock, double target_deg,
                                                 double tolerance_deg, double timeout_s, double poll_interval_s);

struct ScpiPositionerOptions {
  /// Endpoint (line_link.hpp): a tty path (/tmp/ats-rig/positioner) or "tcp://host:port".
  std::string device;
  SerialSettings serial;        ///< serial devices only: 9600 8N1 by default
  int reply_timeout_ms = 1000;
  double min_angle_deg = -360;  ///< refused before sending when outside (fatal)
  double max_angle_deg = 360;
};

/// Positioner speaking the command set above over a LineLink (serial line or
/// TCP socket). Not thread-safe.
class ScpiPositioner final : public Positioner {
 public:
  explicit ScpiPositioner(ScpiPositionerOptions options);
  /// Open the link and ask *IDN? (kept in identity()). Fails like
  /// make_line_link, LineLink::open, and fatal on a malformed identity.
  [[nodiscard]] thermal::Status connect();
  void disconnect();
  const std::string& identity() const { return identity_; }

  [[nodiscard]] thermal::Status move_to_deg(double angle_deg) override;
  [[nodiscard]] thermal::Result<double> angle_deg() override;
  [[nodiscard]] thermal::Result<bool> settled() override;
  [[nodiscard]] thermal::Status stop() override;
  [[nodiscard]] thermal::Status reconnect() override;
  std::string endpoint() const override;

 private:
  [[nodiscard]] thermal::Result<std::string> query(const std::string& command);
  [[nodiscard]] thermal::Status send_checked(const std::string& command);

  [[nodiscard]] thermal::Status send(const std::string& command);

  ScpiPositionerOptions options_;
  std::unique_ptr<LineLink> link_;  ///< made by the first connect()
  std::string identity_;
};

}  // namespace ats::station

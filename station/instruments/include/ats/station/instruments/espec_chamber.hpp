// espec_chamber.hpp — the ESPEC ASCII chamber driver (P-300, SCP-220,
// SH-series controllers) behind thermal::Chamber, over a LineLink: a serial
// line (RS-232/485, a USB adapter, the rig's pseudo-terminal) or a TCP socket
// ("tcp://host:port"), lines ending CR LF. What each command and reply means:
// thermal/espec_codec.hpp and docs/chamber-protocols.md; what differs between
// controller models: the protocol file (thermal/espec_protocol.hpp).
//
//   read()              TEMP? (PV, SP, limits) then MON? (mode, alarm count);
//                       running = mode is the protocol's run word (CONSTANT);
//                       alarm_bits = the alarm count (0 = no alarm)
//   write_setpoint_c    TEMP, S<v> with the protocol's decimals; fatal for a
//                       setpoint outside the protocol's range (never sent)
//   start() / stop()    MODE, CONSTANT / MODE, <stop word> (STANDBY or OFF)
//   ramp                none: constant mode only (has_ramp_rate() false)
//   identity()          the reply to the protocol's identity query (ROM?)
//
// Retry policy is explicit (thermal::LinkConfig retries / backoff_ms): one
// command is sent at most retries + 1 times after a retryable failure (a
// timeout, "NA:DATA NOT READY"). Each exchange first drops any late reply to
// an earlier command.
//
// Not copyable (owns its link), not thread-safe.
#pragma once

#include "ats/station/instruments/line_link.hpp"
#include "ats/thermal/chamber.hpp"
#include "ats/thermal/espec_protocol.hpp"
#include "ats/thermal/link_config.hpp"

#include <memory>
#include <string>
#include <string_view>

namespace ats::station {

class EspecChamber final : public thermal::Chamber {
 public:
  /// `link` not opened yet (make_line_link(endpoint, serial, LineEnding::crlf)).
  /// `link_config`: response_timeout_ms per reply, retries, backoff_ms.
  EspecChamber(std::unique_ptr<LineLink> link, thermal::EspecProtocol protocol, thermal::LinkConfig link_config);

  /// Open the link, ask the identity query, then check the controller against
  /// its protocol file before anything moves (nothing is written when a check
  /// fails; every failure is fatal and names the endpoint):
  ///   1. TEMP?: PV and SP plausible (chamber_check.hpp); the controller's
  ///      upper and lower limits inside the protocol's range (a controller
  ///      set to °F reports e.g. 356 for 180 °C and is refused, "°F?" said);
  ///   2. MODE? answers a mode word;
  ///   3. the controller takes a setpoint: SP − one wire step (or + when SP
  ///      is at the bottom of the range) is written and must read back, then
  ///      the held SP is written back and must read back (a controller that
  ///      answers "OK" and keeps its setpoint is refused). The step is one
  ///      digit of the protocol's decimals (0.1 °C): no chamber moves for it.
  /// Link failures (timeouts) stay retryable.
  [[nodiscard]] thermal::Status connect();

  [[nodiscard]] thermal::Result<thermal::ChamberReading> read() override;
  [[nodiscard]] thermal::Status write_setpoint_c(double setpoint_c) override;
  /// TEMP? → SP.
  [[nodiscard]] thermal::Result<double> read_setpoint_c() override;
  /// One wire step (10^−decimals °C): what "TEMP, S<v>" can hold.
  double setpoint_resolution_c(double setpoint_c) const override;
  bool has_ramp_rate() const override { return false; }
  [[nodiscard]] thermal::Status write_ramp_rate_c_per_min(double rate_c_per_min) override;
  [[nodiscard]] thermal::Status start() override;
  [[nodiscard]] thermal::Status stop() override;
  bool may_restore_mode() const override { return protocol_.remote_restore; }
  /// "espec:<link endpoint>", e.g. "espec:serial:/dev/pts/7@9600 8N1".
  std::string endpoint() const override;
  std::string identity() const override { return identity_; }

  /// One command line out, one reply line back (with the retry policy); a
  /// refusal ("NA: …") comes back as its Error. For the rig-time probe and
  /// diagnostics; the Chamber methods above are what the station uses.
  [[nodiscard]] thermal::Result<std::string> query(std::string_view command);

  const thermal::EspecProtocol& protocol() const { return protocol_; }

 private:
  [[nodiscard]] thermal::Result<std::string> exchange_once(std::string_view command);
  [[nodiscard]] thermal::Status command(const std::string& line);
  [[nodiscard]] thermal::Status check_takes_setpoint(double held_c);

  std::unique_ptr<LineLink> link_;
  thermal::EspecProtocol protocol_;
  thermal::LinkConfig config_;
  std::string identity_;
};

/// Make the link for `endpoint` (serial path or tcp://host:port, CR LF),
/// build the driver and connect() it. Fails as make_line_link and connect().
[[nodiscard]] thermal::Result<std::unique_ptr<EspecChamber>> open_espec_chamber(const std::string& endpoint,
                                                                                const SerialSettings& serial,
                                                                                const thermal::EspecProtocol& protocol,
                                                                                const thermal::LinkConfig& link_config);

}  // namespace ats::station

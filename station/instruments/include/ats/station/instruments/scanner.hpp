// scanner.hpp — the DMM / scanner that reads every device in one scan.
//
// One scan reads, in ascending channel order (as SCPI scanners do whatever the
// order of the list), the voltage across each device's load resistor and the
// temperature channels (each device's internal sensor, the fixture sensor).
// The station converts volts to output current with
//     output_ma = volts / R_load_ohm · 1000.
//
// Temperature channels are 4-wire PT100 RTDs configured with
// `CONF:TEMP RTD,85,(@…)` (85 = α 0.00385, the IEC 60751 PT100 curve); the
// instrument linearises and returns °C. See docs/instruments.md.
//
// Outcomes are values: a reply that does not parse or arrives late (after the
// timeout) is an Error whose message keeps the raw reply text — never a silent
// zero. A reply that parses but holds an out-of-range reading (a loose cable:
// overload 9.9E37) is a Scan in which THAT channel carries a fault and no
// value, so the other channels' readings are kept (partial scan).
#pragma once

#include "ats/station/instruments/line_link.hpp"
#include "ats/thermal/error.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ats::station {

enum class ChannelKind { volts_dc, temp_c };

/// What one scan reads and how.
struct ScanConfig {
  std::vector<int> volts_channels;  ///< DC volts across the load resistors, e.g. 101…108
  std::vector<int> temp_channels;   ///< PT100 channels read in °C (internal sensors, fixture)
  double nplc = 10;                 ///< integration time in power-line cycles: 0.02, 0.2, 1, 2, 10, 20, 100 or 200
  double volts_range_v = 10;        ///< DC range sent with CONF:VOLT:DC: 0.1, 1, 10, 100 or 300 V
  /// A volts reading with |V| > over_range_fraction · volts_range_v is out of range
  /// (meters read to 120 % of range; beyond that, or the 9.9E37 overload value, is an error).
  double over_range_fraction = 1.2;
  double temp_min_c = -100;  ///< temperature readings outside [temp_min_c, temp_max_c] are errors
  double temp_max_c = 200;
};

struct ScanReading {
  int channel = 0;
  ChannelKind kind = ChannelKind::volts_dc;
  double value = 0;   ///< volts for volts_dc, °C for temp_c (as received, also when faulted)
  std::string fault;  ///< empty: valid; else why the reading is unusable (e.g. "overload")
};

struct Scan {
  std::vector<ScanReading> readings;  ///< ascending channel order
  std::string raw_reply;              ///< the READ? line exactly as received
  /// Value of `channel` in this scan; nullopt when it was not scanned or its reading is faulted.
  std::optional<double> value(int channel) const;
  /// The fault of `channel`'s reading; nullopt when valid or not scanned.
  std::optional<std::string> fault(int channel) const;
  /// Channels whose reading is faulted, ascending.
  std::vector<int> faulted_channels() const;
  /// Replace `channel`'s reading (a retry of one channel); no-op when not scanned.
  void replace(const ScanReading& reading);
};

/// Time one scan takes: channels × (nplc / mains_hz + settle_s), seconds.
/// E.g. 10 channels at 10 PLC on 50 Hz mains with 2 ms settling: 2.02 s.
/// A sampling interval shorter than this is infeasible.
double scan_duration_s(std::size_t channels, double nplc, double mains_hz, double settle_s);

class Scanner {
 public:
  Scanner() = default;
  Scanner(const Scanner&) = delete;             // owns a hardware link
  Scanner& operator=(const Scanner&) = delete;  // owns a hardware link
  virtual ~Scanner() = default;

  /// `*IDN?`: "maker,model,serial,firmware". Fails retryable on timeout,
  /// fatal when the reply does not have four comma-separated fields.
  [[nodiscard]] virtual thermal::Result<std::string> identify() = 0;

  /// Configure channels, NPLC and the scan list, then read the error queue
  /// (`SYST:ERR?`) until empty. Fails fatal on an invalid config (message names
  /// the field) or a non-empty error queue (message lists the instrument's
  /// errors); retryable on link timeouts.
  [[nodiscard]] virtual thermal::Status configure(const ScanConfig& config) = 0;

  /// One scan (`READ?`) of the configured list. Fails retryable when no reply
  /// arrives in time or the reply does not parse or has the wrong count (the
  /// message keeps the raw reply); fatal when not configured or the link is
  /// gone (device hung up, closed). A reading out of range (overload 9.9E37,
  /// |V| beyond the range, °C beyond the limits) is not a failure of the scan:
  /// that reading carries the fault (with the raw reply), the others are kept.
  [[nodiscard]] virtual thermal::Result<Scan> scan() = 0;

  /// Read one configured channel on its own (a retry of a faulted reading):
  /// the scan list is narrowed to `channel`, read, and restored. The reading
  /// carries a fault when out of range; fails like scan(), and fatal when the
  /// channel is not in the configuration.
  [[nodiscard]] virtual thermal::Result<ScanReading> read_channel(int channel) = 0;

  /// Close the link and open it again at the same endpoint, then identify
  /// (`*IDN?`). The configuration is gone afterwards: configure() again.
  /// Fails like connecting did (the link is left closed). Transport-neutral:
  /// whatever the link is (serial line, TCP), the caller only asks for this.
  [[nodiscard]] virtual thermal::Status reconnect() = 0;

  /// Human-readable endpoint, e.g. "scpi:/dev/pts/7@9600 8N1", "scpi:tcp://10.0.0.5:5025".
  virtual std::string endpoint() const = 0;
};

struct ScpiScannerOptions {
  /// Endpoint (line_link.hpp): a tty path (/dev/ttyUSB0, /tmp/ats-rig/scanner)
  /// or a LAN instrument's raw SCPI socket "tcp://host:5025".
  std::string device;
  SerialSettings serial;           ///< serial devices only: 9600 8N1 by default
  int reply_timeout_ms = 1000;     ///< for short queries (*IDN?, SYST:ERR?)
  double mains_hz = 50;            ///< for the READ? timeout: scan_duration_s + reply_timeout_ms
  double settle_s = 0.002;         ///< per-channel relay settling assumed by the READ? timeout
  int max_queue_errors = 20;       ///< SYST:ERR? reads after configure before giving up
};

/// SCPI scanner (Keysight 34970A / 34972A / DAQ970A style command set) on a
/// serial line or a TCP socket (LineLink: the commands are the same).
/// Commands sent: see docs/instruments.md. Not thread-safe.
class ScpiScanner final : public Scanner {
 public:
  explicit ScpiScanner(ScpiScannerOptions options);

  /// Open the link (serial line or TCP connection) and ask `*IDN?`; keeps the
  /// identity. Fails like make_line_link, LineLink::open and identify().
  [[nodiscard]] thermal::Status connect();
  void disconnect();

  [[nodiscard]] thermal::Result<std::string> identify() override;
  [[nodiscard]] thermal::Status configure(const ScanConfig& config) override;
  [[nodiscard]] thermal::Result<Scan> scan() override;
  [[nodiscard]] thermal::Result<ScanReading> read_channel(int channel) override;
  [[nodiscard]] thermal::Status reconnect() override;
  std::string endpoint() const override;

  const std::string& identity() const { return identity_; }

  /// Tell a virtual rig's scanner which station run starts: `SYSTem:RIG:RUN "<guid>"`
  /// (docs/instruments.md); its simulated devices then draw that run's run-to-run state.
  /// Rig only — the station sends it when its clock probe found a rig: an instrument would
  /// queue error -113. Fails like the other commands (and with the queued error).
  [[nodiscard]] thermal::Status announce_rig_run(const std::string& guid);
  /// Raw text of the last line received (for diagnostics).
  const std::string& last_raw_reply() const { return last_raw_; }

 private:
  [[nodiscard]] thermal::Status send(const std::string& command);
  /// send() after dropping any input not read yet (a late reply to an earlier command).
  [[nodiscard]] thermal::Status send_fresh(const std::string& command);
  [[nodiscard]] thermal::Result<std::string> query(const std::string& command, int timeout_ms);
  [[nodiscard]] thermal::Status check_error_queue(const std::string& context);
  /// Range check of one reading: "" when valid, else why not (with the raw reply).
  std::string range_fault(const ScanReading& r, const std::string& raw) const;

  ScpiScannerOptions options_;
  std::unique_ptr<LineLink> link_;  ///< made by the first connect()
  std::string identity_;
  std::string last_raw_;
  std::optional<ScanConfig> config_;
  std::vector<ScanReading> layout_;  ///< channel/kind of each reply field, ascending channel
};

/// Validate a ScanConfig: non-empty, channels 101…399 with slot channel 01…40,
/// no channel listed twice, allowed NPLC and range. Fails fatal naming the field.
[[nodiscard]] thermal::Status validate(const ScanConfig& config);

}  // namespace ats::station

// sim_scanner_server.hpp — a simulated SCPI scanner served on a pseudo-terminal.
//
// Serves the command subset of docs/instruments.md ("Scanner protocol") on a
// pty, or on a TCP socket as a LAN scanner's raw SCPI socket (options.tcp_port),
// in its own thread, so ScpiScanner talks to it exactly as to hardware.
// Values come from a ScanSource at the current simulated time. Integration
// time is simulated: channel i of a scan (ascending order) is sampled at
//     t_i = t_0 + i · (nplc / mains_hz + settle_s) + (nplc / mains_hz) / 2
// (middle of its integration window), where t_0 = clock.now_s() when READ?
// arrives; the whole scan takes n · (nplc / mains_hz + settle_s) sim seconds
// (last_scan_duration_s()). In stepped mode (time_scale 0) the server never
// sleeps; with time_scale > 0 it sleeps duration / time_scale wall seconds
// before replying, like a real meter integrating at that speed-up.
//
// Readings are printed with 7 significant digits ("%+.6E", 6½-digit meter).
//
// Thread safety: ScanSource::value() and Clock::now_s() are called from the
// server thread; the rig must make them safe against its own physics thread.
#pragma once

#include "ats/station/rig/line_server.hpp"
#include "ats/station/instruments/scanner.hpp"
#include "ats/station/instruments/scpi.hpp"
#include "ats/thermal/clock.hpp"
#include "ats/thermal/error.hpp"

#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station {

/// Where the simulated scanner's readings come from.
class ScanSource {
 public:
  virtual ~ScanSource() = default;
  /// Reading of `channel` at simulated time `time_s`: volts for volts_dc
  /// channels, °C for temp_c channels. In stepped mode `time_s` runs ahead of
  /// clock.now_s() by up to one scan duration (the clock does not move during a
  /// scan), so the source must evaluate slightly in the future (e.g. hold or
  /// extrapolate its physics); the station then advances the clock past the scan.
  /// Called from the server thread with the server's state locked: do not call
  /// back into the SimScannerServer from here.
  virtual double value(int channel, ChannelKind kind, double time_s) = 0;
  /// The station announced run `guid` (rig-only command `SYSTem:RIG:RUN "<guid>"`):
  /// the simulated devices draw that run's run-to-run state. Default: ignored.
  virtual void announce_run(std::string_view guid) { (void)guid; }
};

/// Faults the next READ? suffers (one each time inject_fault is called).
enum class ScannerFault {
  garbage_reply,  ///< reply line of non-numeric noise
  no_reply,       ///< no reply at all: the client times out
  late_reply,     ///< correct reply, sent late_reply_delay_s wall seconds late
  out_of_range,   ///< the fault channel reads +9.900000E+37 (overload)
};

struct SimScannerOptions {
  std::string link_path;                          ///< pty: symlink to make, e.g. /tmp/ats-rig/scanner ("" = none)
  /// Serve on TCP 127.0.0.1:tcp_port instead of a pty (0 = a free port); link_path is then unused.
  std::optional<int> tcp_port;
  std::string identity = "ATS,SIM-SCANNER,0,1.0";  ///< *IDN? reply
  double mains_hz = 50;
  double settle_s = 0.002;        ///< per-channel relay settling, sim seconds
  double time_scale = 0;          ///< 0 = stepped (never sleep); > 0: sim seconds per wall second
  double late_reply_delay_s = 0.3;  ///< wall seconds a late_reply is held back
};

class SimScannerServer {
 public:
  SimScannerServer(ScanSource& source, const thermal::Clock& clock, SimScannerOptions options = {});
  ~SimScannerServer() { stop(); }
  SimScannerServer(const SimScannerServer&) = delete;             // owns a pty and a thread
  SimScannerServer& operator=(const SimScannerServer&) = delete;  // owns a pty and a thread

  /// Create the pty (and symlink), or listen on TCP, and start serving. Fails
  /// fatal like PtyPair::open / TcpLineServer::start.
  [[nodiscard]] thermal::Status start();
  void stop();
  /// Endpoint the station opens: the symlink, /dev/pts/N, or "tcp://127.0.0.1:PORT".
  const std::string& client_path() const;

  /// Make the next READ? suffer `fault`; `channel` picks the channel for
  /// out_of_range (0 = first channel of the scan). Faults queue up in order.
  void inject_fault(ScannerFault fault, int channel = 0);
  /// A loose cable on `channel`: its next `reads` readings (every READ? that
  /// includes it, a whole scan or one channel) read +9.900000E+37 (overload);
  /// reads < 0: until cleared with reads = 0.
  void set_open_channel(int channel, int reads);
  /// Put an error in the SCPI error queue, as if the instrument had raised it.
  void push_error(int code, const std::string& text);
  /// Refuse the next setting command (not a query and not a common '*' command,
  /// e.g. CONF:VOLT:DC): it is ignored and {code, text} goes into the error queue.
  void fail_next_command(int code, const std::string& text);

  /// Sim seconds the last READ? integrated, and each channel's sample time.
  double last_scan_duration_s() const;
  std::vector<double> last_sample_times_s() const;
  long reads_served() const;

 private:
  struct ChannelSetup {
    ChannelKind kind = ChannelKind::volts_dc;
    double nplc = 10;
  };
  struct PendingFault {
    ScannerFault fault;
    int channel;
  };
  void handle(const std::string& line);
  void handle_read();
  void handle_configure(const scpi::Command& c, ChannelKind kind);
  void handle_nplc(const scpi::Command& c, ChannelKind kind);
  void handle_scan(const scpi::Command& c);
  void error(int code, const std::string& text);  // caller holds mutex_

  ScanSource& source_;
  const thermal::Clock& clock_;
  SimScannerOptions options_;
  std::unique_ptr<LineServer> server_;  ///< PtyLineServer or TcpLineServer, made by start()

  mutable std::mutex mutex_;
  std::map<int, ChannelSetup> channels_;
  std::vector<int> scan_list_;  ///< ascending
  std::deque<scpi::QueueError> errors_;
  std::deque<PendingFault> faults_;
  std::map<int, int> open_channels_;  ///< channel -> overload readings left (< 0: forever)
  std::optional<scpi::QueueError> fail_next_command_;
  double last_duration_s_ = 0;
  std::vector<double> last_times_s_;
  long reads_ = 0;
};

}  // namespace ats::station

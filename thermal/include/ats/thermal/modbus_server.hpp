// modbus_server.hpp — the chamber simulator's Modbus server (TCP on loopback
// or RTU on a serial device / pseudo-terminal), serving a RegisterMap file on
// top of a SimulatedController, plus the simulator control block
// (sim_control.hpp) for stepped time and fault injection.
//
// Register semantics (driver ↔ server use the same map file):
//   pv ← air_temp_c(), setpoint ↔ setpoint_c(), product_temp ← product_temp_c(),
//   ramp_rate ↔ ramp_rate_c_per_min(), run ↔ running() (run_value / stop_value),
//   alarm ↔ alarm_bits().
// Exceptions answered: ILLEGAL FUNCTION for function codes other than 03, 04,
// 06, 16; ILLEGAL DATA ADDRESS for any register not in the map (or the
// control block), writes to read-only registers and writes covering only
// half of a 32-bit value; ILLEGAL DATA VALUE for counts outside 1..125
// (write: 1..123) and values the variable refuses (run register not
// run/stop value, control-block values out of range).
//
// Time: stepped mode (default) moves simulated time only on
// advance_sim_time_s() or a write to sim_control::kAdvanceMs; scaled mode
// advances the model by wall_dt · time_scale on the server thread (every
// ≤ 10 ms of wall time). Either way the model is advanced in sub-steps of at
// most max_step_s.
//
// Threads: start() runs the server on its own thread; every public method is
// thread-safe (one mutex guards the model and the fault settings). The server
// owns its libmodbus context, sockets and thread: non-copyable.
#pragma once

#include "ats/thermal/link_config.hpp"
#include "ats/thermal/error.hpp"
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/simulated_controller.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>

namespace ats::thermal {

enum class SimTimeMode { stepped, scaled };

struct ModbusServerConfig {
  /// tcp: host (IPv4, usually 127.0.0.1) and port (0 = pick a free port; read
  /// it back with endpoint()); rtu: device path of the server's end of the
  /// line (e.g. one side of a socat pty pair), baud, parity, bits.
  /// unit_id: the unit this server answers (RTU filters on it; TCP answers any unit id).
  ModbusEndpoint endpoint;
  SimTimeMode time_mode = SimTimeMode::stepped;
  double time_scale = 600.0;     ///< scaled mode: simulated s per wall s (> 0)
  double max_step_s = 1.0;       ///< largest single advance_s() given to the model, s (> 0)
  std::uint64_t fault_seed = 1;  ///< seed of the RNG deciding which replies are dropped/corrupted
};

/// Counters since start(). A request is counted once, whatever happened to it.
struct ServerStats {
  long requests = 0;    ///< complete requests received for this unit
  long replies = 0;     ///< normal replies sent
  long exceptions = 0;  ///< exception replies sent
  long dropped = 0;     ///< replies withheld by the drop fault
  long corrupted = 0;   ///< replies sent corrupted
  long ignored_silent = 0;  ///< requests ignored while silent (wall-time or simulated-time silence)
};

class ChamberModbusServer {
 public:
  /// `model` must outlive the server. No I/O until start().
  ChamberModbusServer(SimulatedController& model, RegisterMap map, ModbusServerConfig config);
  ~ChamberModbusServer();  ///< stops the server
  ChamberModbusServer(const ChamberModbusServer&) = delete;             // owns sockets + thread
  ChamberModbusServer& operator=(const ChamberModbusServer&) = delete;  // owns sockets + thread

  /// Open the listening socket (TCP) or the serial device (RTU) and start the
  /// server thread. Fatal when the address is in use, the device cannot be
  /// opened or the configuration is invalid (message names the endpoint).
  [[nodiscard]] Status start();
  /// Stop the thread and close every socket (idempotent; returns within ~20 ms).
  void stop();
  bool running() const { return thread_.joinable(); }

  /// Where a client connects: the configured endpoint with the real TCP port
  /// (after start(), when port 0 was asked). For RTU this is the server's
  /// device; the client opens the other end of the pty pair.
  ModbusEndpoint endpoint() const;

  // --- simulated time -------------------------------------------------------
  /// Advance simulated time by dt_s (>= 0) seconds, in sub-steps of max_step_s.
  void advance_sim_time_s(double dt_s);
  double sim_time_s() const;
  void set_time_mode(SimTimeMode mode, double time_scale);
  SimTimeMode time_mode() const;

  // --- faults (apply to controller-map registers, never to the control block)
  /// Percent (0..100) of replies never sent; decided per request by the seeded RNG.
  void set_drop_reply_percent(double percent);
  /// Percent (0..100) of replies sent corrupted (RTU: CRC inverted; TCP: transaction id inverted).
  void set_corrupt_reply_percent(double percent);
  /// Ignore every request for `wall_s` seconds of wall time from now. In
  /// scaled mode simulated time keeps running meanwhile (wall_s · scale);
  /// in stepped mode it stands still (advance requests are ignored too).
  void go_silent_for_s(double wall_s);
  /// Ignore every controller-map request while simulated time < sim_s (an
  /// outage measured in simulated time: in stepped mode the control block
  /// keeps answering, so the client advances time through the outage, which
  /// ends when sim_time_s() reaches sim_s). sim_s <= sim_time_s() or NaN ends
  /// any such silence. Same as writing sim_control::kSilentUntilSimMs.
  void silence_until_sim_s(double sim_s);
  /// The simulated time the controller map stays silent until, s (0: not silent).
  double silent_until_sim_s() const;
  /// OR / clear bits of the model's alarm word.
  void raise_alarm_bits(std::uint32_t bits);
  void clear_alarm_bits(std::uint32_t bits);
  /// The controller uses the other word order than its map (sim_control::kWordOrderSwapped).
  void set_word_order_swapped(bool swapped);
  /// Front panel (sim_control::kPanel): kPanelOff stops the loop now (a remote
  /// run write restarts it); kPanelOffLocked also ignores remote run writes;
  /// kPanelNormal lifts the lock (the loop stays as it is).
  void set_panel(int panel);

  ServerStats stats() const;

  /// Run f(SimulatedController&) under the server's lock (e.g. the rig reading
  /// device temperatures for its instruments while the server runs).
  template <class F>
  auto with_model(F&& f) {
    std::lock_guard lock(mutex_);
    return f(model_);
  }

  struct Impl;  // request handling and transport loops (modbus_server*.cpp)

 private:
  void run_tcp();                                // server thread, TCP: many clients via select()
  void run_rtu();                                // server thread, RTU: one serial line
  void tick();                                   // scaled-time advance, every loop pass
  void serve(const std::uint8_t* req, int len);  // one request: silence, verdict, faults, reply

  SimulatedController& model_;
  mutable std::mutex mutex_;
  std::unique_ptr<Impl> impl_;
  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
};

}  // namespace ats::thermal

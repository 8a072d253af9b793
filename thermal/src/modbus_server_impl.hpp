// modbus_server_impl.hpp — private state of ChamberModbusServer (not installed).
//
// modbus_server.cpp: lifecycle, transport loops (TCP many clients, RTU), time ticks, faults.
// modbus_server_requests.cpp: request validation, register image refresh, writes → model.
#pragma once

#include "ats/thermal/modbus_server.hpp"

#include <modbus/modbus.h>

#include <chrono>
#include <cstdint>
#include <random>
#include <vector>

namespace ats::thermal {

/// What to answer to one request.
struct Verdict {
  int exception_code = 0;     ///< 0: normal reply; else a MODBUS_EXCEPTION_* code
  bool control_block = false; ///< request addressed the simulator control block (no faults)
  bool is_read = false;       ///< FC 03/04 (reply carries register data)
};

struct ChamberModbusServer::Impl {
  using WallClock = std::chrono::steady_clock;

  Impl(SimulatedController& m, RegisterMap rm, ModbusServerConfig c);
  ~Impl();

  // --- under the server mutex ---------------------------------------------
  /// Validate and carry out one request (ADU as modbus_receive returned it).
  Verdict process(const std::uint8_t* req, int len);
  /// Encode the model's current values (and the control block) into `mapping`.
  void refresh();
  void advance(double dt_s);
  bool silent(WallClock::time_point now) const { return now < silent_until; }
  /// Controller-map requests are ignored: simulated time has not reached silent_until_sim_s.
  /// True when the request's first register address lies in the control block.
  bool addresses_control_block(const std::uint8_t* req, int len) const;
  bool sim_silent() const { return silent_until_sim_s > 0.0 && model.sim_time_s() < silent_until_sim_s; }

  SimulatedController& model;
  RegisterMap map;
  ModbusServerConfig config;
  ModbusEndpoint actual;  ///< endpoint with the real port after start()

  // transport (server thread only, after start())
  modbus_t* ctx = nullptr;
  modbus_mapping_t* mapping = nullptr;
  int header_length = 0;
  int listen_fd = -1;
  std::vector<int> clients;

  // register ownership: index into vars per address, -1 = not in the map
  std::vector<const RegisterSpec*> vars;
  std::vector<int> holding_owner;
  std::vector<int> input_owner;

  // time and faults
  SimTimeMode mode = SimTimeMode::stepped;
  double time_scale = 1.0;
  double drop_percent = 0.0;
  double corrupt_percent = 0.0;
  WallClock::time_point silent_until{};
  double silent_until_sim_s = 0.0;  ///< simulated-time silence of the controller map, s (0: none)
  bool word_order_swapped = false;  ///< 32-bit values served / decoded in the other word order
  int panel = 0;                    ///< sim_control::kPanel*
  /// The spec as the simulated controller uses it (the other word order when swapped).
  RegisterSpec as_served(const RegisterSpec& spec) const;
  void set_panel(int p);
  WallClock::time_point last_tick{};
  std::mt19937_64 rng;
  ServerStats stats;

 private:
  int check_read(RegisterType type, int address, int count) const;
  int write_holding(int address, const std::vector<std::uint16_t>& values);
  int apply_control(int address, const std::uint16_t* words);
  int apply_var(const RegisterSpec& spec, const std::uint16_t* words);
};

/// Build the reply frame (ADU) the server would send for `req`, as bytes, for
/// the corrupt-reply fault: RTU frames get their CRC inverted, TCP frames
/// their transaction id inverted. Register data comes from `mapping`.
std::vector<std::uint8_t> corrupt_reply_frame(bool rtu, const std::uint8_t* req, int header_length,
                                              const Verdict& v, const modbus_mapping_t* mapping);

/// CRC-16/MODBUS (poly 0xA001 reflected, init 0xFFFF) of `len` bytes.
std::uint16_t modbus_crc16(const std::uint8_t* data, size_t len);

}  // namespace ats::thermal

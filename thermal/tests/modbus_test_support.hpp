// modbus_test_support.hpp — a deterministic SimulatedController double and
// server/driver fixtures shared by the Modbus tests (not the physics model:
// that is ChamberModel, tested elsewhere).
#pragma once

#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_pty_pair.hpp"
#include "ats/thermal/modbus_server.hpp"
#include "ats/thermal/register_map.hpp"
#include "ats/thermal/simulated_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <unistd.h>

namespace ats::thermal::testing {

/// Known-answer controller: while running, air moves toward the setpoint at
/// exactly kSlewCPerS; product temperature is air − kProductOffsetC. No noise.
class FakeController final : public SimulatedController {
 public:
  static constexpr double kSlewCPerS = 0.1;
  static constexpr double kProductOffsetC = 1.5;

  void advance_s(double dt_s) override {
    ++advance_calls;
    largest_step_s = std::max(largest_step_s, dt_s);
    time_s += dt_s;
    if (run) air_c += std::clamp(sp_c - air_c, -kSlewCPerS * dt_s, kSlewCPerS * dt_s);
  }
  double sim_time_s() const override { return time_s; }
  double air_temp_c() const override { return air_c; }
  double product_temp_c() const override { return air_c - kProductOffsetC; }
  double device_temp_c(int) const override { return air_c - kProductOffsetC; }
  int device_count() const override { return 1; }
  double setpoint_c() const override { return sp_c; }
  double working_setpoint_c() const override { return sp_c; }
  void set_setpoint_c(double v) override {
    sp_c = v;
    ++setpoint_writes;
  }
  double ramp_rate_c_per_min() const override { return ramp_c_per_min; }
  void set_ramp_rate_c_per_min(double v) override { ramp_c_per_min = v; }
  bool running() const override { return run; }
  void set_running(bool r) override { run = r; }
  std::uint32_t alarm_bits() const override { return alarms; }
  void set_alarm_bits(std::uint32_t b) override { alarms = b; }

  double time_s = 0.0;
  double air_c = 23.5;
  double sp_c = 20.0;
  double ramp_c_per_min = 0.0;
  bool run = false;
  std::uint32_t alarms = 0;
  int advance_calls = 0;
  int setpoint_writes = 0;  ///< every write that reached the setpoint variable
  double largest_step_s = 0.0;
};

inline RegisterMap builtin_map(const std::string& name) {
  auto m = load_register_map(builtin_register_map_dir() + "/" + name + ".toml");
  if (!m) throw std::runtime_error(m.error().message);
  return m.value();
}

/// A fresh directory under the build tree's tmp (removed by the destructor).
struct TempDir {
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "ats-modbus-XXXXXX").string();
    path = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string path;
};

enum class Wire { tcp, rtu };
inline const char* wire_name(Wire w) { return w == Wire::tcp ? "tcp" : "rtu"; }

/// A started server on loopback TCP (port 0) or on one end of a socat pty
/// pair, plus the endpoint a client uses.
struct ServedChamber {
  ServedChamber(Wire wire, const RegisterMap& map, ModbusServerConfig cfg = {}) {
    if (wire == Wire::tcp) {
      cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0, map.default_unit_id);
    } else {
      auto st = pty.open(dir.path);
      if (!st) throw std::runtime_error(st.error().message);
      cfg.endpoint = ModbusEndpoint::rtu(pty.a_path(), 19200, map.default_unit_id);
    }
    server = std::make_unique<ChamberModbusServer>(model, map, cfg);
    auto st = server->start();
    if (!st) throw std::runtime_error(st.error().message);
    client_endpoint = server->endpoint();
    if (wire == Wire::rtu) client_endpoint.device = pty.b_path();
  }
  ~ServedChamber() { server->stop(); }

  /// Run f(FakeController&) under the server's lock.
  template <class F>
  auto fake(F&& f) {
    return server->with_model([&](SimulatedController& m) { return f(static_cast<FakeController&>(m)); });
  }

  FakeController model;
  TempDir dir;
  PtyPair pty;
  std::unique_ptr<ChamberModbusServer> server;
  ModbusEndpoint client_endpoint;
};

/// Fast link settings for loopback tests: the server answers in well under
/// a millisecond, so 200 ms only fires on real silence.
inline LinkConfig test_link(int retries = 1) {
  LinkConfig c;
  c.response_timeout_ms = 200;
  c.byte_timeout_ms = 50;
  c.retries = retries;
  c.backoff_ms = 10;
  return c;
}

}  // namespace ats::thermal::testing

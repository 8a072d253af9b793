// rig.hpp — the virtual rig: chamber simulator + simulated instruments in one
// process, serving the same protocols as hardware (DESIGN.md).
//
//   chamber      ChamberModel (fixtures/rig/chamber.toml) behind a
//                ChamberModbusServer on 127.0.0.1 (port from the plan, or free),
//                using the plan's register map (default watlow-f4t).
//                With an ESPEC chamber (the plan's [chamber] protocol, or
//                RigOptions::chamber_protocol) the same model also answers the
//                ESPEC command set on a pty (SimEspecServer, at the plan's
//                chamber device, default /tmp/ats-rig/chamber); the Modbus
//                server then serves only its time (control block, free port).
//   devices      one SimAccelerometer per device (fixtures/rig/devices.toml),
//                mounted on the simulated fixture: case temperature of device i
//                = ChamberModel::device_temp_c(i); input axis a_i = cos θ,
//                a_p = sin θ of the positioner angle θ (or the device's fixed
//                orientation without a positioner).
//   scanner      SimScannerServer on a pty (symlink at the plan's scanner
//                device, default /tmp/ats-rig/scanner), or on TCP 127.0.0.1
//                (scanner_tcp_port, or the port of a plan's "tcp://host:port"
//                scanner device) as a LAN scanner's SCPI socket: output channels read
//                volts = output_ma · R_load / 1000, temperature channels read
//                the device's internal sensor, the fixture channel the
//                chamber's product probe.
//   positioner   SimPositionerServer on a pty (plan's positioner device,
//                default /tmp/ats-rig/positioner).
//   time         one simulated clock, the chamber model's: stepped (moves only
//                when the station writes the sim-control advance register) or
//                scaled (time_scale × wall time). Every simulator reads it.
//
// With a state file (rig_state.hpp) the rig saves its chamber's state while it
// serves and comes back with it when started again after a kill.
//
// With a plan, device i of the plan is wired to devices.toml entry
// i mod N (its serial, channels and load from the plan; seed shifted per
// reuse so reused parameters still give distinct noise).
#pragma once

#include "ats/station/plan/plan.hpp"
#include "ats/station/instruments/positioner.hpp"
#include "ats/station/sim/sim_accelerometer.hpp"
#include "ats/station/rig/sim_espec_server.hpp"
#include "ats/station/rig/sim_positioner_server.hpp"
#include "ats/station/rig/sim_scanner_server.hpp"
#include "ats/thermal/chamber_model.hpp"
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_server.hpp"

#include <condition_variable>
#include <filesystem>
#include <cstdint>
#include <memory>
#include <mutex>
#include <thread>
#include <optional>
#include <string>

namespace ats::station {

struct RigOptions {
  std::filesystem::path params_dir;    ///< holds chamber.toml and devices.toml
  bool stepped = true;                 ///< false: scaled
  double time_scale = 600.0;           ///< scaled mode: sim s per wall s (1..65535)
  std::optional<Plan> plan;            ///< wiring and endpoints; none: devices.toml as is
  std::optional<int> port;             ///< overrides the plan's TCP port (0 = free port)
  /// Serve the scanner on TCP 127.0.0.1:PORT instead of a pty (0 = a free port).
  /// None: TCP at the port of a plan's "tcp://host:port" scanner device, else a pty.
  std::optional<int> scanner_tcp_port;
  std::string link_dir = "/tmp/ats-rig";  ///< where pty links go without a plan
  double initial_temp_c = NAN;         ///< overrides chamber.toml's initial temperature when finite
  /// State file (rig_state.hpp): saved every kStateSave_s while serving,
  /// restored at start when it exists (a rig killed and started again). "" = none.
  std::filesystem::path state_file;
  /// Fixed run seed: the devices draw their run-to-run state from it instead of
  /// the GUID the station announces (SYSTem:RIG:RUN), so every run of the rig
  /// draws the same (reproducible tests and demonstrations). 0 = the devices'
  /// own seeds alone. None (default): from the announced GUID.
  std::optional<std::uint64_t> run_seed;
  /// Without a plan: the chamber speaks this protocol file's ESPEC command set
  /// (a name in thermal/protocols, e.g. "espec-p300", or a path); "" = Modbus.
  /// With a plan the plan's [chamber] decides (giving both must agree).
  std::string chamber_protocol;
};

struct RigEndpoints {
  std::string chamber;        ///< "tcp://127.0.0.1:PORT unit 1", or the ESPEC chamber's pty path
  int chamber_port = 0;       ///< the Modbus server's port (with ESPEC: its control block only)
  std::string chamber_protocol = "modbus";  ///< "modbus" or the ESPEC protocol file's name
  std::string scanner;        ///< path or "tcp://127.0.0.1:PORT" the station opens
  int scanner_port = 0;       ///< its TCP port; 0 on a pty
  std::string positioner;     ///< "" when none
  bool stepped = true;
  double time_scale = 1.0;
  int devices = 0;
  bool restored = false;      ///< started from its state file
};

/// The ESPEC chamber the rig serves for `options`: its protocol and the pty
/// link path; nullopt for a Modbus chamber. Fatal when the protocol file does
/// not load, the plan's ESPEC chamber is on TCP (the rig serves a pty), or
/// chamber_protocol and the plan disagree. (sim_espec_server.cpp)
struct RigEspecChamber {
  thermal::EspecProtocol protocol;
  std::string link_path;
};
[[nodiscard]] thermal::Result<std::optional<RigEspecChamber>> rig_espec_chamber(const RigOptions& options);

/// Default parameter directory: <repo>/fixtures/rig.
std::filesystem::path default_rig_params_dir();

class VirtualRig {
 public:
  /// Load parameters, build the models, start every server. Fatal with one
  /// line naming the file/field or endpoint on failure (e.g. port in use).
  [[nodiscard]] static thermal::Result<std::unique_ptr<VirtualRig>> start(const RigOptions& options);
  ~VirtualRig();
  VirtualRig(const VirtualRig&) = delete;             // owns servers, ptys and threads
  VirtualRig& operator=(const VirtualRig&) = delete;

  const RigEndpoints& endpoints() const { return endpoints_; }
  /// {"type":"rig_ready","chamber":…,"chamber_port":…,"scanner":…,"scanner_port":…,"positioner":…,
  ///  "time_mode":"stepped"|"scaled","time_scale":…,"devices":…,"pid":…}
  std::string endpoints_json() const;

  thermal::ChamberModbusServer& chamber_server() { return *server_; }
  SimScannerServer& scanner_server() { return *scanner_; }
  SimPositionerServer* positioner_server() { return positioner_.get(); }
  /// The ESPEC face of the chamber; null for a Modbus chamber.
  SimEspecServer* espec_server() { return espec_.get(); }
  /// Simulated time, s.
  double sim_time_s() const { return server_->sim_time_s(); }
  /// Stop every server (idempotent); saves the state file one last time.
  void stop();

  struct Parts;  // models and the scan source (rig.cpp)

  VirtualRig();  // use start()

 private:
  std::unique_ptr<Parts> parts_;
  std::unique_ptr<thermal::ChamberModbusServer> server_;
  std::unique_ptr<SimScannerServer> scanner_;
  std::unique_ptr<SimPositionerServer> positioner_;
  std::unique_ptr<SimEspecServer> espec_;
  RigEndpoints endpoints_;
  std::filesystem::path state_file_;
  std::thread state_saver_;
  std::mutex saver_mutex_;
  std::condition_variable saver_wake_;
  bool saver_stop_ = false;
  void save_state();
};

}  // namespace ats::station

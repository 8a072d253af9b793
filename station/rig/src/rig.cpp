#include "ats/station/rig/rig.hpp"

#include "ats/station/rig/rig_state.hpp"

#include "ats/station/sim/sim_accelerometer_config.hpp"
#include "ats/station/sim/sim_thermal_cycles.hpp"
#include "ats/thermal/chamber_params.hpp"
#include "ats/thermal/register_map.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <map>
#include <mutex>
#include <system_error>

namespace ats::station {

namespace {
// Longest stretch of simulated time a restored rig catches up on (the chamber
// going on while the rig was away): a day covers any restart a test makes.
constexpr double kMaxCatchUp_s = 86400.0;

double unix_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// Seed shift for a devices.toml entry reused by a plan with more devices.
constexpr std::uint64_t kReuseSeedStride = 7919;
// Simulated table: slews 180° in a quarter second so a two-position plan fits
// its interval; settles in a quarter of the plan's settle_s (the plan's figure is the
// station's allowance, the table is faster than that).
constexpr double kTableRate_deg_per_s = 720.0;
constexpr double kTableSettleFraction = 0.25;

using thermal::fatal;

/// The rig's one simulated clock, read by every simulator: the chamber model's time.
class ServerClock final : public thermal::Clock {
 public:
  explicit ServerClock(const thermal::ChamberModbusServer*& server) : server_(server) {}
  double now_s() const override { return server_ ? server_->sim_time_s() : 0.0; }
  void wait_until_s(double) override {}  // simulators never wait on it

 private:
  const thermal::ChamberModbusServer*& server_;
};

struct Wiring {
  int output_channel = 0;
  int temp_channel = 0;  // 0: none
  double fixed_angle_deg = 0.0;
};
}  // namespace

struct VirtualRig::Parts : public ScanSource {
  thermal::ChamberParams chamber_params;
  std::unique_ptr<thermal::ChamberModel> model;
  std::vector<SimAccelerometer> accels;
  std::vector<Wiring> wiring;
  std::map<int, int> device_of_volts, device_of_temp;  // channel -> device index
  std::vector<int> fixture_channels;
  std::vector<double> last_time_s;                     // per device: the model needs non-decreasing time
  // Per device: thermal cycles it went through; cycle n reads run n's training
  // scatter (SimAccelerometer::start_run). Empty when the plan has one cycle.
  std::vector<std::optional<ThermalCycleCounter>> cycles;
  const thermal::ChamberModbusServer* server = nullptr;
  SimPositionerServer* positioner = nullptr;
  ServerClock clock{server};
  std::mutex mutex;  // the scanner thread is the only caller; kept for safety

  double case_temp_c(int i) {
    return const_cast<thermal::ChamberModbusServer*>(server)->with_model(
        [&](thermal::SimulatedController& m) { return m.device_temp_c(i); });
  }

  std::optional<std::uint64_t> fixed_run_seed;  // RigOptions::run_seed

  // Run seed = FNV-1a 64 of the GUID text: the same run, the same draws
  // (or the rig's fixed run seed, whatever the run).
  void announce_run(std::string_view guid) override {
    std::uint64_t h = 0xcbf29ce484222325ULL;
    for (unsigned char c : guid) h = (h ^ c) * 0x100000001b3ULL;
    if (fixed_run_seed) h = *fixed_run_seed;
    std::lock_guard lock(mutex);
    for (auto& a : accels) a.set_run_seed(h);
  }

  double value(int channel, ChannelKind kind, double time_s) override {
    std::lock_guard lock(mutex);
    if (kind == ChannelKind::volts_dc) {
      auto it = device_of_volts.find(channel);
      if (it == device_of_volts.end()) return 0.0;  // unwired channel: open input reads ~0 V
      const int i = it->second;
      const double t = std::max(time_s, last_time_s[static_cast<std::size_t>(i)]);
      last_time_s[static_cast<std::size_t>(i)] = t;
      const double angle = positioner ? positioner->angle_deg_now() : wiring[static_cast<std::size_t>(i)].fixed_angle_deg;
      const AxisInputs g = gravity_at_angle(angle);
      const double case_c = case_temp_c(i);
      auto& counter = cycles[static_cast<std::size_t>(i)];
      if (counter && counter->update(case_c)) accels[static_cast<std::size_t>(i)].start_run(counter->cycles());
      return accels[static_cast<std::size_t>(i)].output_volts(t, case_c, g.a_i_g, g.a_p_g, g.a_o_g);
    }
    if (auto it = device_of_temp.find(channel); it != device_of_temp.end()) {
      const int i = it->second;
      const double t = std::max(time_s, last_time_s[static_cast<std::size_t>(i)]);
      last_time_s[static_cast<std::size_t>(i)] = t;
      return accels[static_cast<std::size_t>(i)].internal_temp_c(t, case_temp_c(i));
    }
    // Fixture PT100 (or any other temperature channel): the fixture probe.
    return const_cast<thermal::ChamberModbusServer*>(server)->with_model(
        [](thermal::SimulatedController& m) { return m.product_temp_c(); });
  }
};

std::filesystem::path default_rig_params_dir() { return std::filesystem::path(ATS_SOURCE_DIR) / "fixtures" / "rig"; }

VirtualRig::VirtualRig() = default;
VirtualRig::~VirtualRig() { stop(); }

void VirtualRig::stop() {
  {
    std::lock_guard lock(saver_mutex_);
    saver_stop_ = true;
  }
  saver_wake_.notify_all();
  if (state_saver_.joinable()) {
    state_saver_.join();
    save_state();
  }
  if (espec_) espec_->stop();
  if (scanner_) scanner_->stop();
  if (positioner_) positioner_->stop();
  if (server_) server_->stop();
}

void VirtualRig::save_state() {
  RigState st = server_->with_model([](thermal::SimulatedController& m) {
    RigState s;
    s.sim_time_s = m.sim_time_s();
    s.air_temp_c = m.air_temp_c();
    s.fixture_temp_c = m.product_temp_c();
    for (int i = 0; i < m.device_count(); ++i) s.device_temps_c.push_back(m.device_temp_c(i));
    s.setpoint_c = m.setpoint_c();
    s.ramp_rate_c_per_min = m.ramp_rate_c_per_min();
    s.running = m.running();
    return s;
  });
  st.saved_unix_s = unix_now_s();
  (void)save_rig_state(state_file_, st);  // best effort: the next save tries again
}

thermal::Result<std::unique_ptr<VirtualRig>> VirtualRig::start(const RigOptions& o) {
  auto rig = std::unique_ptr<VirtualRig>(new VirtualRig());
  rig->parts_ = std::make_unique<Parts>();
  Parts& p = *rig->parts_;
  p.fixed_run_seed = o.run_seed;

  const auto chamber_file = (o.params_dir / "chamber.toml").string();
  auto params = thermal::load_chamber_params(chamber_file);
  if (!params) return std::unexpected(params.error());
  p.chamber_params = params.value();
  if (std::isfinite(o.initial_temp_c)) p.chamber_params.initial_temp_c = o.initial_temp_c;

  // A rig started again after a kill: the chamber as it was.
  std::optional<RigState> restored;
  if (!o.state_file.empty() && std::filesystem::exists(o.state_file)) {
    auto st = load_rig_state(o.state_file);
    if (!st) return std::unexpected(st.error());
    restored = st.value();
    const auto& d = restored->device_temps_c;
    p.chamber_params.initial_temp_c =
        d.empty() ? restored->fixture_temp_c : std::accumulate(d.begin(), d.end(), 0.0) / static_cast<double>(d.size());
  }

  auto devs = load_devices_toml((o.params_dir / "devices.toml").string());
  if (!devs) return std::unexpected(devs.error());
  const auto& pool = devs.value().devices;
  if (pool.empty()) return fatal((o.params_dir / "devices.toml").string() + ": no [[device]]");

  // ---- wiring ---------------------------------------------------------------
  std::vector<SimAccelerometerParams> chosen;
  if (o.plan) {
    for (std::size_t i = 0; i < o.plan->devices.size(); ++i) {
      const DeviceSpec& d = o.plan->devices[i];
      SimAccelerometerParams a = pool[i % pool.size()];
      a.seed += kReuseSeedStride * (i / pool.size());
      a.serial = d.serial;
      a.output_channel = d.output_channel;
      a.temp_channel = d.temp_channel.value_or(0);
      a.r_load_ohm = d.load_ohm;
      chosen.push_back(a);
      p.wiring.push_back({d.output_channel, d.temp_channel.value_or(0),
                          d.positions_deg.empty() ? 0.0 : d.positions_deg.front()});
    }
    if (o.plan->fixture_channel) p.fixture_channels.push_back(*o.plan->fixture_channel);
  } else {
    chosen = pool;
    for (const auto& a : pool) p.wiring.push_back({a.output_channel, a.temp_channel, 0.0});
    p.fixture_channels = devs.value().fixture_temp_channels;
  }
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    p.accels.emplace_back(chosen[i]);
    p.accels.back().start_run(0);
    if (chosen[i].output_channel > 0) p.device_of_volts[chosen[i].output_channel] = static_cast<int>(i);
    if (chosen[i].temp_channel > 0) p.device_of_temp[chosen[i].temp_channel] = static_cast<int>(i);
  }
  p.last_time_s.assign(chosen.size(), 0.0);
  p.cycles.assign(chosen.size(), o.plan ? cycle_counter_for(o.plan->profile) : std::nullopt);
  p.model = std::make_unique<thermal::ChamberModel>(p.chamber_params, static_cast<int>(chosen.size()));
  if (restored) {
    p.model->set_setpoint_c(restored->setpoint_c);
    p.model->set_ramp_rate_c_per_min(restored->ramp_rate_c_per_min);
    p.model->set_running(restored->running);
    // On scaled time the chamber went on while the rig was away.
    if (!o.stepped) p.model->advance_s(std::clamp((unix_now_s() - restored->saved_unix_s) * o.time_scale, 0.0, kMaxCatchUp_s));
  }

  // ---- chamber server ---------------------------------------------------------
  std::string map_path;
  int port = 0, unit = 1;
  auto espec = rig_espec_chamber(o);
  if (!espec) return std::unexpected(espec.error());
  if (espec.value()) {  // ESPEC chamber: the Modbus server keeps the clock (control block) on a free port
    auto found = thermal::find_register_map("watlow-f4t", "");
    if (!found) return std::unexpected(found.error());
    map_path = found.value();
  } else if (o.plan) {
    map_path = o.plan->chamber.register_map.string();
    unit = o.plan->chamber.unit_id;
    if (const auto* tcp = std::get_if<TcpEndpoint>(&o.plan->chamber.transport)) port = tcp->port;
    else return fatal("plan " + o.plan->path.string() + ": chamber.transport: the rig serves Modbus TCP only (use transport = \"tcp\")");
  } else {
    auto found = thermal::find_register_map("watlow-f4t", "");
    if (!found) return std::unexpected(found.error());
    map_path = found.value();
  }
  if (o.port) port = *o.port;
  auto map = thermal::load_register_map(map_path);
  if (!map) return std::unexpected(map.error());
  thermal::ModbusServerConfig sc;
  sc.endpoint = thermal::ModbusEndpoint::tcp("127.0.0.1", port, unit);
  sc.time_mode = o.stepped ? thermal::SimTimeMode::stepped : thermal::SimTimeMode::scaled;
  sc.time_scale = o.time_scale;
  rig->server_ = std::make_unique<thermal::ChamberModbusServer>(*p.model, map.value(), sc);
  if (auto st = rig->server_->start(); !st) return std::unexpected(st.error());
  p.server = rig->server_.get();
  if (espec.value()) {
    rig->espec_ = std::make_unique<SimEspecServer>(*rig->server_, o.time_scale, espec.value()->protocol);
    if (auto st = rig->espec_->start(espec.value()->link_path); !st) return std::unexpected(st.error());
  }

  // ---- instruments ------------------------------------------------------------
  std::optional<int> scanner_tcp = o.scanner_tcp_port;
  if (!scanner_tcp && o.plan && is_tcp_endpoint(o.plan->scanner.device))
    if (auto a = parse_tcp_endpoint(o.plan->scanner.device)) scanner_tcp = a->port;
  const std::string scanner_link = scanner_tcp ? "" : o.plan ? o.plan->scanner.device : o.link_dir + "/scanner";
  const bool with_positioner = o.plan ? o.plan->positioner.has_value() : true;
  const std::string positioner_link =
      with_positioner ? (o.plan ? o.plan->positioner->device : o.link_dir + "/positioner") : "";
  for (const auto& link : {scanner_link, positioner_link}) {
    if (link.empty()) continue;
    std::error_code ec;
    std::filesystem::create_directories(std::filesystem::path(link).parent_path(), ec);
    if (ec) return fatal("cannot create the directory of " + link + ": " + ec.message());
  }
  if (with_positioner) {
    SimPositionerOptions po;
    po.link_path = positioner_link;
    po.rate_deg_per_s = kTableRate_deg_per_s;
    po.settle_s = (o.plan ? o.plan->positioner->settle_s : 2.0) * kTableSettleFraction;
    rig->positioner_ = std::make_unique<SimPositionerServer>(p.clock, po);
    if (auto st = rig->positioner_->start(); !st) return std::unexpected(st.error());
    p.positioner = rig->positioner_.get();
  }
  SimScannerOptions so;
  so.link_path = scanner_link;
  so.tcp_port = scanner_tcp;
  so.time_scale = o.stepped ? 0.0 : o.time_scale;
  if (o.plan) {
    so.mains_hz = o.plan->scanner.mains_hz;
    so.settle_s = o.plan->scanner.settle_ms / 1000.0;
  }
  rig->scanner_ = std::make_unique<SimScannerServer>(p, p.clock, so);
  if (auto st = rig->scanner_->start(); !st) return std::unexpected(st.error());

  RigEndpoints& e = rig->endpoints_;
  e.chamber = rig->espec_ ? rig->espec_->client_path() : rig->server_->endpoint().to_string();
  if (espec.value()) e.chamber_protocol = espec.value()->protocol.name;
  e.chamber_port = rig->server_->endpoint().port;
  e.scanner = rig->scanner_->client_path();
  if (scanner_tcp) e.scanner_port = parse_tcp_endpoint(e.scanner).value().port;
  e.positioner = rig->positioner_ ? rig->positioner_->client_path() : "";
  e.stepped = o.stepped;
  e.time_scale = o.stepped ? 1.0 : o.time_scale;
  e.devices = static_cast<int>(chosen.size());
  e.restored = restored.has_value();
  if (!o.state_file.empty()) {
    rig->state_file_ = o.state_file;
    VirtualRig* self = rig.get();
    rig->state_saver_ = std::thread([self] {
      std::unique_lock lock(self->saver_mutex_);
      while (!self->saver_wake_.wait_for(lock, std::chrono::duration<double>(kStateSave_s), [self] { return self->saver_stop_; })) {
        lock.unlock();
        self->save_state();
        lock.lock();
      }
    });
  }
  return rig;
}

std::string VirtualRig::endpoints_json() const {
  const RigEndpoints& e = endpoints_;
  nlohmann::json j{{"type", "rig_ready"},
                   {"chamber", e.chamber},
                   {"chamber_port", e.chamber_port},
                   {"chamber_protocol", e.chamber_protocol},
                   {"scanner", e.scanner},
                   {"scanner_port", e.scanner_port},
                   {"positioner", e.positioner},
                   {"time_mode", e.stepped ? "stepped" : "scaled"},
                   {"time_scale", e.time_scale},
                   {"devices", e.devices},
                   {"restored", e.restored},
                   {"pid", static_cast<long>(::getpid())}};
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace ats::station

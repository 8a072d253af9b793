// modbus_bench.cpp — Modbus throughput of the chamber driver against baselines
// measured in the same run:
//  1. TCP on loopback: transactions/s through ModbusChamber::read() (generic
//     map: 2 transactions per read) vs a bare libmodbus loop making the same two
//     reads (input 0..3, holding 0..5), both against the same simulator server,
//     alternating for 3 rounds (best of each). Target: ratio >= 0.8 and >= 10 k/s.
//  2. RTU at 19200 8N1 over a socat pty pair: time per transaction (read one
//     holding register) vs the line-rate limit of a real serial line:
//       t_line = (request + reply bytes) · 10 bit / baud + 2 · 3.5 char times
//     (a pty does not throttle to the baud rate, so the ratio shows the
//     protocol/software overhead only; on a real line the wire dominates).
#include "ats/thermal/modbus_chamber.hpp"
#include "ats/thermal/modbus_pty_pair.hpp"
#include "ats/thermal/modbus_server.hpp"
#include "ats/thermal/register_map.hpp"

#include <benchmark/benchmark.h>
#include <modbus/modbus.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <unistd.h>

namespace {

using namespace ats::thermal;
using Clock = std::chrono::steady_clock;

class StillController final : public SimulatedController {  // constant values: the bench measures the wire
 public:
  void advance_s(double dt_s) override { t_s += dt_s; }
  double sim_time_s() const override { return t_s; }
  double air_temp_c() const override { return 21.5; }
  double product_temp_c() const override { return 20.0; }
  double device_temp_c(int) const override { return 20.0; }
  int device_count() const override { return 1; }
  double setpoint_c() const override { return sp_c; }
  double working_setpoint_c() const override { return sp_c; }
  void set_setpoint_c(double v) override { sp_c = v; }
  double ramp_rate_c_per_min() const override { return 0.0; }
  void set_ramp_rate_c_per_min(double) override {}
  bool running() const override { return run; }
  void set_running(bool r) override { run = r; }
  std::uint32_t alarm_bits() const override { return 0; }
  void set_alarm_bits(std::uint32_t) override {}
  double t_s = 0.0, sp_c = 20.0;
  bool run = false;
};

RegisterMap map_named(const char* name) {
  auto m = load_register_map(builtin_register_map_dir() + "/" + name + ".toml");
  if (!m) {
    std::fprintf(stderr, "%s\n", m.error().message.c_str());
    std::exit(3);
  }
  return m.value();
}

constexpr int kRounds = 3;

struct Figures {
  // per round; Google Benchmark calls a function several times while sizing
  // the iteration count, the last call (the measured run) overwrites its slot
  double driver_tx_per_s[kRounds] = {}, bare_tx_per_s[kRounds] = {};
  double rtu_tx_ms = 0, rtu_line_ms = 0;
} figures;

StillController tcp_model;
std::unique_ptr<ChamberModbusServer> tcp_server;

int tcp_port() {
  if (!tcp_server) {
    ModbusServerConfig cfg;
    cfg.endpoint = ModbusEndpoint::tcp("127.0.0.1", 0);
    tcp_server = std::make_unique<ChamberModbusServer>(tcp_model, map_named("generic"), cfg);
    if (auto st = tcp_server->start(); !st) {
      std::fprintf(stderr, "%s\n", st.error().message.c_str());
      std::exit(3);
    }
  }
  return tcp_server->endpoint().port;
}

void BM_DriverTcpRead(benchmark::State& state) {
  auto made = make_modbus_chamber(ModbusEndpoint::tcp("127.0.0.1", tcp_port()), map_named("generic"), LinkConfig{});
  if (!made) {
    state.SkipWithError(made.error().message.c_str());
    return;
  }
  auto chamber = std::move(made).value();
  auto* driver = static_cast<ModbusChamber*>(chamber.get());
  const long tx0 = driver->link_stats().transactions;
  const auto t0 = Clock::now();
  for (auto _ : state) {
    auto r = chamber->read();
    if (!r) {
      state.SkipWithError(r.error().message.c_str());
      break;
    }
    benchmark::DoNotOptimize(r);
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  const double tx = static_cast<double>(driver->link_stats().transactions - tx0);
  figures.driver_tx_per_s[state.range(0)] = tx / s;
  state.counters["tx_per_s"] = benchmark::Counter(tx, benchmark::Counter::kIsRate);
}

void BM_BareLibmodbusTcpRead(benchmark::State& state) {
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", tcp_port());
  if (!ctx || modbus_connect(ctx) == -1) {
    state.SkipWithError("bare libmodbus connect failed");
    return;
  }
  std::uint16_t in[4], hr[6];
  long tx = 0;
  const auto t0 = Clock::now();
  for (auto _ : state) {
    if (modbus_read_input_registers(ctx, 0, 4, in) != 4 || modbus_read_registers(ctx, 0, 6, hr) != 6) {
      state.SkipWithError(modbus_strerror(errno));
      break;
    }
    tx += 2;
    benchmark::DoNotOptimize(in);
    benchmark::DoNotOptimize(hr);
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  figures.bare_tx_per_s[state.range(0)] = tx / s;
  state.counters["tx_per_s"] = benchmark::Counter(static_cast<double>(tx), benchmark::Counter::kIsRate);
  modbus_close(ctx);
  modbus_free(ctx);
}

constexpr int kBaud = 19200;
constexpr int kBitsPerChar = 10;        // 8N1: start + 8 data + stop
constexpr int kRequestBytes = 8;        // unit, fc 03, address(2), count(2), CRC(2)
constexpr int kReplyBytes = 7;          // unit, fc, byte count, 1 register(2), CRC(2)
constexpr double kInterFrameChars = 3.5;  // Modbus RTU silent interval before each frame

void BM_DriverRtuReadOneRegister(benchmark::State& state) {
  char tmpl[] = "/tmp/ats-modbus-bench-XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  StillController model;
  const RegisterMap map = map_named("watlow-f4");
  {
    PtyPair pty;
    if (auto st = pty.open(dir); !st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    ModbusServerConfig cfg;
    cfg.endpoint = ModbusEndpoint::rtu(pty.a_path(), kBaud);
    ChamberModbusServer server(model, map, cfg);
    if (auto st = server.start(); !st) {
      state.SkipWithError(st.error().message.c_str());
      return;
    }
    ModbusLink link(ModbusEndpoint::rtu(pty.b_path(), kBaud), LinkConfig{});
    std::uint16_t w[1];
    long tx = 0;
    const auto t0 = Clock::now();
    for (auto _ : state) {
      if (auto st = link.read_registers(RegisterType::holding, map.pv.address, 1, w, "pv"); !st) {
        state.SkipWithError(st.error().message.c_str());
        break;
      }
      ++tx;
    }
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    figures.rtu_tx_ms = tx > 0 ? 1000.0 * s / static_cast<double>(tx) : 0.0;
    state.counters["tx_per_s"] = benchmark::Counter(static_cast<double>(tx), benchmark::Counter::kIsRate);
    server.stop();
  }
  std::filesystem::remove_all(dir);
  const double char_s = static_cast<double>(kBitsPerChar) / kBaud;
  figures.rtu_line_ms = 1000.0 * ((kRequestBytes + kReplyBytes) * char_s + 2.0 * kInterFrameChars * char_s);
}
BENCHMARK(BM_DriverRtuReadOneRegister)->MinTime(1.0)->UseRealTime();

}  // namespace

// Driver and bare loop alternate for kRounds rounds and the best rate of each
// kind is compared, so a burst of load from other processes on the shared
// cores does not land on one side only.

int main(int argc, char** argv) {
  for (int round = 0; round < kRounds; ++round) {
    benchmark::RegisterBenchmark("BM_DriverTcpRead", BM_DriverTcpRead)->Arg(round)->MinTime(0.5)->UseRealTime();
    benchmark::RegisterBenchmark("BM_BareLibmodbusTcpRead", BM_BareLibmodbusTcpRead)->Arg(round)->MinTime(0.5)->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (tcp_server) tcp_server->stop();
  const double driver = *std::max_element(figures.driver_tx_per_s, figures.driver_tx_per_s + kRounds);
  const double bare = *std::max_element(figures.bare_tx_per_s, figures.bare_tx_per_s + kRounds);
  std::printf("\nModbus TCP loopback (generic map, 2 transactions per Chamber::read):\n");
  std::printf("  driver         %10.0f transactions/s (best of %d rounds)\n", driver, kRounds);
  std::printf("  bare libmodbus %10.0f transactions/s (best of %d rounds)\n", bare, kRounds);
  if (bare > 0)
    std::printf("  ratio driver/bare = %.3f (target >= 0.8; driver target >= 10000/s)\n", driver / bare);
  std::printf("Modbus RTU %d 8N1 over a pty (read 1 holding register, %d + %d bytes):\n", kBaud,
              kRequestBytes, kReplyBytes);
  std::printf("  measured      %8.3f ms/transaction\n", figures.rtu_tx_ms);
  std::printf("  line-rate     %8.3f ms/transaction (bytes x 10 bit / baud + 2 x 3.5 chars)\n", figures.rtu_line_ms);
  if (figures.rtu_line_ms > 0)
    std::printf("  ratio measured/line-rate = %.3f (a pty does not throttle to the baud rate)\n",
                figures.rtu_tx_ms / figures.rtu_line_ms);
  return 0;
}

// cmd_rig.cpp — `ats rig [--params DIR] [--time-scale N | --stepped] [--plan PLAN] [--port N] [--state FILE]
//                       [--scanner-tcp PORT]`.
//
// Starts the virtual rig (station/include/ats/station/rig/rig.hpp) in this
// process: chamber simulator on Modbus TCP 127.0.0.1 (or, with an ESPEC
// chamber — the plan's [chamber] protocol or --chamber-protocol — its ESPEC
// command set on a pty, the Modbus server keeping only the clock), simulated scanner and
// positioner on pseudo-terminals (the scanner on TCP 127.0.0.1 with
// --scanner-tcp PORT, 0 = a free port), simulated accelerometers in the chamber.
// When every server is up it prints ONE JSON line on stdout:
//   {"type":"rig_ready","chamber":"tcp://127.0.0.1:15020 unit 1","chamber_port":15020,
//    "scanner":"/tmp/ats-rig/scanner","scanner_port":0,"positioner":"/tmp/ats-rig/positioner",
//    "time_mode":"stepped","time_scale":1,"devices":4,"pid":1234}
// then serves until SIGINT or SIGTERM (exit 0). Stepped time (default) moves
// only when the station advances it (`ats run` does so by itself); with
// --time-scale N simulated time runs N × wall time.
// With --state FILE the chamber's state is saved while serving and restored
// when the rig starts again (station/rig rig_state.hpp): kill it, start it
// again with the same --port and --state, and the station sees a link outage.
// Exit 1 on a bad plan or parameter file, 3 when a server cannot start.
#include "command_registry.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/station/rig/rig.hpp"

#include <csignal>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>

namespace {

struct RigArgs {
  std::string params_dir;
  double time_scale = 0.0;
  bool stepped = false;
  std::string plan_path;
  int port = -1;
  int scanner_tcp = -1;
  std::string state_file;
  std::optional<std::uint64_t> run_seed;
  std::string chamber_protocol;
};

int run_rig(const RigArgs& a) {
  using namespace ats::station;
  RigOptions o;
  o.params_dir = a.params_dir.empty() ? default_rig_params_dir() : std::filesystem::path(a.params_dir);
  o.stepped = a.time_scale <= 0.0;
  if (a.time_scale > 0.0) o.time_scale = a.time_scale;
  if (a.port >= 0) o.port = a.port;
  if (a.scanner_tcp >= 0) o.scanner_tcp_port = a.scanner_tcp;
  o.state_file = a.state_file;
  o.run_seed = a.run_seed;
  o.chamber_protocol = a.chamber_protocol;
  if (!a.plan_path.empty()) {
    auto loaded = load_plan(a.plan_path);
    if (!loaded.ok()) {
      for (const auto& e : loaded.errors) std::cerr << format_plan_error(e) << "\n";
      return ats::app::kExitBadInput;
    }
    o.plan = *loaded.plan;
  }
  // Block the stop signals before any server thread starts, so only sigwait sees them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  auto rig = VirtualRig::start(o);
  if (!rig) {
    std::cerr << "ats rig: " << rig.error().message << "\n";
    return rig.error().message.find(".toml") != std::string::npos ? ats::app::kExitBadInput : ats::app::kExitRuntime;
  }
  auto owned = std::move(rig).value();
  std::cout << owned->endpoints_json() << std::endl;
  int sig = 0;
  sigwait(&stop_signals, &sig);
  owned->stop();
  return ats::app::kExitOk;
}

}  // namespace

ATS_REGISTER_COMMAND("rig", 40, [](CLI::App& app) {
  auto args = std::make_shared<RigArgs>();
  auto* sub = app.add_subcommand("rig", "Run the virtual rig: chamber simulator + simulated scanner, positioner and accelerometers");
  sub->add_option("--params", args->params_dir, "directory with chamber.toml and devices.toml (default fixtures/rig)");
  auto* scale = sub->add_option("--time-scale", args->time_scale, "simulated seconds per wall second (scaled time)")
                    ->check(CLI::Range(1.0, 65535.0));
  sub->add_flag("--stepped", args->stepped, "stepped time: moves only when the station advances it (default)")
      ->excludes(scale);
  sub->add_option("--plan", args->plan_path, "plan whose devices, channels and endpoints the rig serves");
  sub->add_option("--port", args->port, "Modbus TCP port (0 = any free port; default: the plan's, else free)")
      ->check(CLI::Range(0, 65535));
  sub->add_option("--scanner-tcp", args->scanner_tcp,
                  "serve the scanner on TCP 127.0.0.1:PORT (raw SCPI socket, as a LAN scanner) instead of a pty "
                  "(0 = any free port)")
      ->check(CLI::Range(0, 65535));
  sub->add_option("--state", args->state_file,
                  "state file: saved while serving, restored at start when it exists (a rig killed and started again)");
  sub->add_option("--run-seed", args->run_seed,
                  "draw every run's run-to-run state from this seed instead of the run's GUID (0 = the devices' own "
                  "seeds): reproducible runs");
  sub->add_option("--chamber-protocol", args->chamber_protocol,
                  "serve an ESPEC chamber with this protocol file (name in thermal/protocols, e.g. espec-p300, or a "
                  "path) on a pty instead of Modbus TCP (default: the plan's [chamber], else Modbus)");
  ats::app::set_run(sub, [args] { return run_rig(*args); });
});

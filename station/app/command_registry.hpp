// command_registry.hpp — how `ats` subcommands plug in.
//
// Each subcommand lives in its own station/app/cmd_<name>.cpp and registers a
// setup function with ATS_REGISTER_COMMAND. main() creates the CLI11 app, calls
// every registered setup function (ordered by `order`, then name), parses, and
// runs the callback of the chosen subcommand. Callbacks return the process exit
// code: 0 success, 1 bad input / failed check, 2 usage error, 3 runtime failure.
//
// A setup function adds its subcommand to `app` and stores, with
// `set_run(sub, fn)`, the function run when that subcommand is chosen.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace ats::app {

using RunFn = std::function<int()>;
using SetupFn = std::function<void(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  int order;
  SetupFn setup;
};

/// All registered commands (filled before main() by static registrars).
std::vector<CommandEntry>& command_registry();

/// Remember `fn` as the body of subcommand `sub`; main() runs it after parsing.
void set_run(CLI::App* sub, RunFn fn);

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitRuntime = 3;

struct CommandRegistrar {
  CommandRegistrar(std::string name, int order, SetupFn setup) {
    command_registry().push_back({std::move(name), order, std::move(setup)});
  }
};

}  // namespace ats::app

#define ATS_CONCAT_INNER(a, b) a##b
#define ATS_CONCAT(a, b) ATS_CONCAT_INNER(a, b)
/// ATS_REGISTER_COMMAND("plan", 10, [](CLI::App& app) { ... });
#define ATS_REGISTER_COMMAND(name, order, fn) \
  static ::ats::app::CommandRegistrar ATS_CONCAT(ats_cmd_registrar_, __LINE__)(name, order, fn)

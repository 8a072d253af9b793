// main.cpp — the `ats` executable: builds the CLI from the registered
// subcommands (station/app/cmd_*.cpp) and runs the chosen one.
#include "ats/version.h"
#include "command_registry.hpp"

#include <algorithm>
#include <iostream>
#include <map>

namespace ats::app {

std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}

namespace {
std::map<const CLI::App*, RunFn>& run_table() {
  static std::map<const CLI::App*, RunFn> table;
  return table;
}
}  // namespace

void set_run(CLI::App* sub, RunFn fn) { run_table()[sub] = std::move(fn); }

}  // namespace ats::app

int main(int argc, char** argv) {
  using namespace ats::app;
  CLI::App app{"ats — thermal test station for pendulous quartz accelerometers"};
  app.set_version_flag("--version", std::string(ats_software_version()));
  app.require_subcommand(1);

  auto& registry = command_registry();
  std::sort(registry.begin(), registry.end(), [](const CommandEntry& a, const CommandEntry& b) {
    return a.order != b.order ? a.order < b.order : a.name < b.name;
  });
  for (auto& entry : registry) entry.setup(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitUsage;
  }

  // Run the deepest chosen subcommand that has a body.
  const CLI::App* chosen = &app;
  while (true) {
    auto subs = chosen->get_subcommands();
    if (subs.empty()) break;
    chosen = subs.front();
  }
  for (const CLI::App* c = chosen; c != nullptr; c = c->get_parent()) {
    auto it = run_table().find(c);
    if (it != run_table().end()) {
      try {
        return it->second();
      } catch (const std::exception& e) {
        std::cerr << "ats: internal error: " << e.what() << "\n";
        return kExitRuntime;
      }
    }
  }
  std::cerr << "ats: no action for this command; see --help\n";
  return kExitUsage;
}

// main.cpp — the `ats` executable: builds the CLI from the registered
// subcommands (station/app/cmd_*.cpp) and runs the chosen one.
#include "ats/db/names.hpp"
#include "ats/version.h"
#include "command_registry.hpp"

#include <algorithm>
#include <iostream>
#include <map>
#include <optional>
#include <string>
#include <vector>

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

namespace {

/// "ats report", "ats db info": the command path of `app` for messages.
std::string command_path(const CLI::App* app) {
  std::string path;
  for (const CLI::App* a = app; a != nullptr; a = a->get_parent())
    path = a->get_parent() ? " " + a->get_name() + path : "ats" + path;
  return path;
}

/// Before parsing: a word where a subcommand is expected that is none of them
/// ("ats reprot") gets one line with the closest names, exit 2. nullopt = all known.
std::optional<int> check_subcommand_words(CLI::App& app, int argc, char** argv) {
  CLI::App* current = &app;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') return std::nullopt;  // options from here on: CLI11 checks them
    const auto subs = current->get_subcommands([](CLI::App*) { return true; });
    if (subs.empty()) return std::nullopt;  // a positional argument (plan file, CSV file)
    CLI::App* next = nullptr;
    std::vector<std::string> names;
    for (CLI::App* sub : subs) {
      names.push_back(sub->get_name());
      if (sub->check_name(word)) next = sub;
    }
    if (next == nullptr) {
      std::cerr << command_path(current) << ": unknown command '" << word << "'"
                << db::did_you_mean(db::closest_names(word, names)) << " (" << command_path(current)
                << " --help lists them)\n";
      return kExitUsage;
    }
    current = next;
  }
  return std::nullopt;
}

/// After an ExtrasError: the deepest chosen subcommand and one line per unknown option
/// with the closest option names of that subcommand.
int explain_extras(CLI::App& app) {
  CLI::App* chosen = &app;
  while (!chosen->get_subcommands().empty()) chosen = chosen->get_subcommands().front();
  std::vector<std::string> names;
  for (const CLI::Option* o : chosen->get_options())
    for (const auto& l : o->get_lnames()) names.push_back("--" + l);
  // One line: the first unknown option (its value, if any, follows it among the extras), or
  // else the first unexpected argument.
  const auto extras = chosen->remaining();
  for (const std::string& extra : extras) {
    const std::string word = extra.substr(0, extra.find('='));
    if (word.rfind("-", 0) != 0) continue;
    std::cerr << command_path(chosen) << ": unknown option '" << word << "'" << db::did_you_mean(db::closest_names(word, names))
              << " (" << command_path(chosen) << " --help lists them)\n";
    return kExitUsage;
  }
  std::cerr << command_path(chosen) << ": unexpected argument"
            << (extras.empty() ? std::string("s") : " '" + extras.front() + "'") << " (" << command_path(chosen)
            << " --help)\n";
  return kExitUsage;
}

/// A CLI11 parse error as one line naming the (deepest chosen) command. An unknown option
/// among the arguments is the likelier cause ("--parm" makes "--param is required"), so
/// it is what the line names when there is one.
int usage_error(CLI::App& app, const CLI::ParseError& e) {
  CLI::App* chosen = &app;
  while (!chosen->get_subcommands().empty()) chosen = chosen->get_subcommands().front();
  for (const std::string& extra : chosen->remaining())
    if (extra.rfind("-", 0) == 0) return explain_extras(app);
  std::string what = e.what();
  while (!what.empty() && (what.back() == '\n' || what.back() == ' ')) what.pop_back();
  std::cerr << command_path(chosen) << ": " << what << " (" << command_path(chosen) << " --help)\n";
  return kExitUsage;
}

}  // namespace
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

  if (auto code = check_subcommand_words(app, argc, argv)) return *code;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ExtrasError&) {
    return explain_extras(app);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const CLI::ParseError& e) {
    // One line, like every other ATS error: "ats fit: --run: expected a run id, … (ats fit --help)".
    return usage_error(app, e);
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

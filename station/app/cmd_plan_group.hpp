// cmd_plan_group.hpp — the `ats plan` subcommand group.
//
// `plan` holds children that work on a plan file: `validate` (cmd_plan.cpp)
// and later `check` (covariance plan check). A file adding a child calls
// plan_group(app) from its ATS_REGISTER_COMMAND setup function and adds its
// subcommand to the returned group; whichever file registers first creates
// the group, so registration order does not matter.
#pragma once

#include <CLI/CLI.hpp>

namespace ats::app {

/// The `plan` group of `app`, created (requiring one child) if not there yet.
inline CLI::App* plan_group(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App* s) { return s->get_name() == "plan"; })) return sub;
  CLI::App* group = app.add_subcommand("plan", "Work on a test-plan file (see docs/plan.md)");
  group->require_subcommand(1);
  return group;
}

}  // namespace ats::app

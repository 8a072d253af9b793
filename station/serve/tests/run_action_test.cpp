// run_action_test.cpp — the operator actions and their names, both ways (supervisor.hpp).
#include "ats/station/serve/supervisor.hpp"

#include <gtest/gtest.h>

namespace run_action_test {

using ats::station::serve::action_name;
using ats::station::serve::parse_run_action;
using ats::station::serve::RunAction;

TEST(RunAction, EachActionIsNamedAsItsRouteAndReadBack) {
  // The names are the last part of POST /api/runs/<id>/(pause|resume|abort) and of the
  // "<name> request" event the supervisor records.
  for (const auto& [action, name] : {std::pair{RunAction::pause, "pause"}, std::pair{RunAction::resume, "resume"},
                                     std::pair{RunAction::abort, "abort"}}) {
    EXPECT_EQ(action_name(action), name);
    EXPECT_EQ(parse_run_action(name), action) << name;
  }
}

TEST(RunAction, AnyOtherTextIsNoAction) {
  EXPECT_EQ(parse_run_action("stop"), std::nullopt);
  EXPECT_EQ(parse_run_action("Pause"), std::nullopt) << "names match exactly";
  EXPECT_EQ(action_name(static_cast<RunAction>(7)), "?");
}

}  // namespace run_action_test

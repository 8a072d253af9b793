#include "ats/station/run/run_recorder.hpp"

namespace ats::station {

db::RunStatus run_status_for(RunState state) {
  switch (state) {
    case RunState::completed: return db::RunStatus::completed;
    case RunState::aborted: return db::RunStatus::aborted;
    case RunState::interrupted: return db::RunStatus::interrupted;
    default: return db::RunStatus::running;
  }
}

}  // namespace ats::station

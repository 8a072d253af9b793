// records.cpp — text forms of the enums stored in the database.
#include "ats/db/records.hpp"

#include "ats/input/enum_names.hpp"

namespace ats::db {
namespace {
constexpr input::EnumNames<RunStatus, 4> kRunStatus{{
    {RunStatus::running, "running"},
    {RunStatus::completed, "completed"},
    {RunStatus::aborted, "aborted"},
    {RunStatus::interrupted, "interrupted"},
}};
constexpr input::EnumNames<EventKind, 6> kEventKind{{
    {EventKind::state, "state"},
    {EventKind::fault, "fault"},
    {EventKind::operator_action, "operator"},
    {EventKind::training, "training"},
    {EventKind::info, "info"},
    {EventKind::warning, "warning"},
}};
}  // namespace

std::string_view to_string(RunStatus s) { return input::name_of(kRunStatus, s, "running"); }
std::optional<RunStatus> parse_run_status(std::string_view text) { return input::value_named(kRunStatus, text); }
std::string_view to_string(EventKind k) { return input::name_of(kEventKind, k, "info"); }
std::optional<EventKind> parse_event_kind(std::string_view text) { return input::value_named(kEventKind, text); }

}  // namespace ats::db

// records.cpp — text forms of the enums stored in the database.
#include "ats/db/records.hpp"

#include <array>
#include <utility>

namespace ats::db {
namespace {
constexpr std::array<std::pair<RunStatus, std::string_view>, 4> kRunStatus{{
    {RunStatus::running, "running"},
    {RunStatus::completed, "completed"},
    {RunStatus::aborted, "aborted"},
    {RunStatus::interrupted, "interrupted"},
}};
constexpr std::array<std::pair<EventKind, std::string_view>, 6> kEventKind{{
    {EventKind::state, "state"},
    {EventKind::fault, "fault"},
    {EventKind::operator_action, "operator"},
    {EventKind::training, "training"},
    {EventKind::info, "info"},
    {EventKind::warning, "warning"},
}};
}  // namespace

std::string_view to_string(RunStatus s) {
  for (const auto& [k, v] : kRunStatus)
    if (k == s) return v;
  return "running";
}
std::optional<RunStatus> parse_run_status(std::string_view text) {
  for (const auto& [k, v] : kRunStatus)
    if (v == text) return k;
  return std::nullopt;
}
std::string_view to_string(EventKind k) {
  for (const auto& [key, v] : kEventKind)
    if (key == k) return v;
  return "info";
}
std::optional<EventKind> parse_event_kind(std::string_view text) {
  for (const auto& [k, v] : kEventKind)
    if (v == text) return k;
  return std::nullopt;
}

}  // namespace ats::db

// start_form.hpp — what the operator types on the start page, applied to a plan.
//
// A plan in --plans DIR is a template: it names the station, the chamber, the
// instruments, one [[devices]] entry per fixture slot (slot i = the i-th entry,
// 1-based), the profile and the limits. Before a run the operator gives, per slot, the
// serial of the unit mounted there (typed, or scanned: a barcode scanner is a
// keyboard), their own name and the production lot. apply_start_form() writes those
// into the plan's text IN PLACE — the string value of `serial` and `lot` of every
// [[devices]] entry and of `operator` in [station] is replaced on its own line, every
// other byte (comments, order, other keys) is kept — so the line numbers of the
// template stay valid and plan errors point at the operator's template file:line. A
// relative register_map path is made absolute, so the new text can be stored elsewhere.
// The text is then validated with the same reader as `ats run` (load_plan_text):
// nothing starts until it validates.
//
// Field checks before the plan is read: each value is trimmed of surrounding white
// space (scanners often send a trailing CR or tab), must be non-empty, at most 64
// bytes, valid UTF-8 and free of control characters; one serial per slot. A field
// that fails names itself ("serial of slot 2: …"). Plan errors about a device's
// serial (e.g. "already used by devices[0]") are also reported on that slot.
#pragma once

#include "ats/station/plan/plan.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace ats::station::serve {

struct StartForm {
  std::vector<std::string> serials;  ///< one per slot, in [[devices]] order
  std::string operator_name;
  std::string lot;
};

/// A problem with one field of the form.
struct FieldError {
  std::string field;    ///< "serial[1]" (1-based slot), "operator" or "lot"
  std::string message;  ///< one line, e.g. "serial of slot 2: empty (type or scan it)"
};

struct PreparedPlan {
  std::string text;                     ///< the plan text with the form applied ("" when a field failed)
  std::optional<Plan> plan;             ///< the validated plan, when there are no errors at all
  std::vector<FieldError> field_errors;
  std::vector<PlanError> plan_errors;   ///< file:line errors, against the template's path
  bool ok() const { return plan.has_value() && field_errors.empty() && plan_errors.empty(); }
};

/// Longest serial, operator or lot, bytes.
inline constexpr std::size_t kMaxFieldBytes = 64;

/// Trim, check (see the file comment) and apply `form` to the plan text `template_text`
/// read from `template_path`, then validate the result. Never throws for bad input.
/// A template that does not read as a plan gives its own errors (and no field is
/// applied); a template whose serial/lot/operator value is not a one-line string on
/// its own key line gives a plan error at that line saying how to write it.
PreparedPlan apply_start_form(const std::string& template_text, const std::filesystem::path& template_path,
                              const StartForm& form);

/// `value` without leading / trailing spaces, tabs, CR and LF.
std::string trim_field(std::string_view value);

}  // namespace ats::station::serve

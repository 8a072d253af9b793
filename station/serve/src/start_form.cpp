#include "ats/station/serve/start_form.hpp"

#include "toml_string_edit.hpp"

#include "ats/input/text.hpp"

#include <toml++/toml.h>

#include <optional>

namespace ats::station::serve {

namespace fs = std::filesystem;

namespace {

/// Length of the valid UTF-8 sequence starting at s[i], 0 when invalid (overlong
/// forms, surrogates and code points above U+10FFFF are invalid).
std::size_t utf8_sequence_length(std::string_view s, std::size_t i) {
  const auto b0 = static_cast<unsigned char>(s[i]);
  if (b0 < 0x80) return 1;
  std::size_t n = 0;
  unsigned cp = 0;
  if ((b0 & 0xE0) == 0xC0) n = 2, cp = b0 & 0x1F;
  else if ((b0 & 0xF0) == 0xE0) n = 3, cp = b0 & 0x0F;
  else if ((b0 & 0xF8) == 0xF0) n = 4, cp = b0 & 0x07;
  else return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(s[i + k]);
    if ((b & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (b & 0x3F);
  }
  const unsigned min_cp[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < min_cp[n] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

/// Why `value` cannot be a serial / operator / lot, nullopt when it can.
std::optional<std::string> field_problem(std::string_view value) {
  if (value.empty()) return "empty (type or scan it)";
  if (value.size() > kMaxFieldBytes)
    return "longer than " + std::to_string(kMaxFieldBytes) + " bytes (" + std::to_string(value.size()) + ")";
  for (std::size_t i = 0; i < value.size();) {
    const std::size_t n = utf8_sequence_length(value, i);
    if (n == 0) return "not valid UTF-8 at byte " + std::to_string(i + 1);
    const auto c = static_cast<unsigned char>(value[i]);
    if (n == 1 && (c < 0x20 || c == 0x7F)) return "control character at byte " + std::to_string(i + 1);
    i += n;
  }
  return std::nullopt;
}

/// "serial[2]" → what the operator reads: "serial of slot 2".
std::string field_label(const std::string& field) {
  if (field.starts_with("serial[")) return "serial of slot " + field.substr(7, field.size() - 8);
  return field;
}

struct Editor {
  const std::string& text;
  const fs::path& path;
  std::vector<TextEdit> edits;
  std::vector<PlanError> errors;

  /// Replace the string at `node` (which holds `current`) with `replacement`.
  void replace(const toml::node* node, const std::string& key, const std::string& current, std::string replacement) {
    if (!node) return;  // the plan validated: every edited key exists
    const auto& where = node->source().begin;
    auto span = locate_string_value(text, where.line, where.column, current);
    if (!span) {
      errors.push_back({path.string(), static_cast<int>(where.line), static_cast<int>(where.column), key,
                        "the start page cannot edit this value: write it as a one-line string, e.g. " + key + " = \"…\""});
      return;
    }
    edits.push_back({*span, std::move(replacement)});
  }
};

/// A relative register-map path (anything that is not a bare name), made absolute
/// against the template's folder; nullopt when nothing needs to change.
std::optional<std::string> absolute_register_map(const Plan& plan, const fs::path& template_path) {
  const std::string& name = plan.chamber.register_map_name;
  const bool bare = name.find('/') == std::string::npos && !name.ends_with(".toml");
  if (bare || fs::path(name).is_absolute()) return std::nullopt;
  return fs::absolute(template_path.parent_path() / name).lexically_normal().string();
}

}  // namespace

std::string trim_field(std::string_view value) {
  constexpr std::string_view kSpace = " \t\r\n";
  const auto b = value.find_first_not_of(kSpace);
  if (b == std::string_view::npos) return "";
  const auto e = value.find_last_not_of(kSpace);
  return std::string(value.substr(b, e - b + 1));
}

PreparedPlan apply_start_form(const std::string& template_text, const fs::path& template_path, const StartForm& form) {
  PreparedPlan out;
  const PlanLoadResult base = load_plan_text(template_text, template_path);
  if (!base.ok()) {
    out.plan_errors = base.errors;
    return out;
  }
  const Plan& plan = *base.plan;

  // ---- the fields ---------------------------------------------------------------------
  StartForm f{{}, trim_field(form.operator_name), trim_field(form.lot)};
  if (form.serials.size() != plan.devices.size())
    out.field_errors.push_back({"serial", "the plan has " + std::to_string(plan.devices.size()) + " slot(s), the form gave " +
                                              std::to_string(form.serials.size()) + " serial(s)"});
  for (std::size_t i = 0; i < form.serials.size(); ++i) {
    f.serials.push_back(trim_field(form.serials[i]));
    const std::string field = "serial[" + std::to_string(i + 1) + "]";
    if (auto p = field_problem(f.serials.back())) out.field_errors.push_back({field, field_label(field) + ": " + *p});
  }
  if (auto p = field_problem(f.operator_name)) out.field_errors.push_back({"operator", "operator: " + *p});
  if (auto p = field_problem(f.lot)) out.field_errors.push_back({"lot", "lot: " + *p});
  if (!out.field_errors.empty()) return out;

  // ---- the values, in place -----------------------------------------------------------
  toml::table doc;
  try {
    doc = toml::parse(std::string_view(template_text), std::string_view(template_path.string()));
  } catch (const toml::parse_error&) {
    return out;  // unreachable: load_plan_text read the same text
  }
  Editor ed{template_text, template_path, {}, {}};
  ed.replace(doc["station"]["operator"].node(), "station.operator", plan.operator_name, input::toml_basic_string(f.operator_name));
  for (std::size_t i = 0; i < plan.devices.size(); ++i) {
    const std::string key = "devices[" + std::to_string(i) + "]";
    auto device = doc["devices"][i];
    ed.replace(device["serial"].node(), key + ".serial", plan.devices[i].serial, input::toml_basic_string(f.serials[i]));
    ed.replace(device["lot"].node(), key + ".lot", plan.devices[i].lot, input::toml_basic_string(f.lot));
  }
  if (auto map = absolute_register_map(plan, template_path))
    ed.replace(doc["chamber"]["register_map"].node(), "chamber.register_map", plan.chamber.register_map_name,
               input::toml_basic_string(*map));
  if (!ed.errors.empty()) {
    out.plan_errors = std::move(ed.errors);
    return out;
  }
  out.text = apply_edits(template_text, std::move(ed.edits));

  // ---- validate what will run ---------------------------------------------------------
  PlanLoadResult applied = load_plan_text(out.text, template_path);
  if (!applied.ok()) {
    out.plan_errors = applied.errors;
    for (const auto& e : applied.errors) {
      // "devices[3].serial" → the field of slot 4.
      if (!e.key.starts_with("devices[") || !e.key.ends_with("].serial")) continue;
      const std::string index = e.key.substr(8, e.key.size() - 8 - 8);
      const std::string field = "serial[" + std::to_string(std::stoul(index) + 1) + "]";
      out.field_errors.push_back({field, field_label(field) + ": " + e.message});
    }
    return out;
  }
  out.plan = std::move(applied.plan);
  return out;
}

}  // namespace ats::station::serve

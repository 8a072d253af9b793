// cmd_trend_spec.cpp — spec-limit file loader (see cmd_trend_spec.hpp, docs/spc.md).
#include "cmd_trend_spec.hpp"

#include "toml_file.hpp"

#include <cstdlib>
#include <set>

namespace ats::app::trend {
namespace {

constexpr const char* kFormat = "ats-spec-limits/1";

std::string at(const std::filesystem::path& p, const toml::source_region& r) {
  return p.string() + ":" + std::to_string(r.begin.line);
}

}  // namespace

std::filesystem::path default_models_dir() {
  const char* env = std::getenv("ATS_MODELS_DIR");
  if (env != nullptr && *env != '\0') return env;
  return std::filesystem::path(ATS_SOURCE_DIR) / "fixtures" / "models";
}

std::optional<SpecFile> load_spec_file(const std::filesystem::path& path, std::string& error) {
  const auto parsed = read_toml_file(path, error);
  if (!parsed) return std::nullopt;
  const toml::table& root = *parsed;
  SpecFile spec;
  spec.path = path;
  auto fail = [&](const toml::node* n, const std::string& key, const std::string& what) {
    error = (n != nullptr ? at(path, n->source()) : path.string() + ":1") + ": key '" + key +
            "': " + what;
    return std::nullopt;
  };
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "format" && key != "model" && key != "limits") {
      return fail(&v, key, "unknown key (expected format, model, limits)");
    }
  }
  const auto* format = root.get("format");
  if (format == nullptr || !format->is_string() || format->value<std::string>() != kFormat) {
    return fail(format, "format", std::string("expected \"") + kFormat + "\"");
  }
  const auto* model = root.get("model");
  if (model == nullptr || !model->is_string() || model->value<std::string>()->empty()) {
    return fail(model, "model", "expected the model name as a non-empty string");
  }
  spec.model = *model->value<std::string>();
  const auto* limits = root.get("limits");
  if (limits == nullptr || !limits->is_table() || limits->as_table()->empty()) {
    return fail(limits, "limits", "expected [limits.<parameter>] tables");
  }
  for (const auto& [pk, pv] : *limits->as_table()) {
    const std::string name = "limits." + std::string(pk.str());
    if (!pv.is_table()) return fail(&pv, name, "expected a table with lower/upper/unit");
    ParameterLimits pl;
    for (const auto& [fk, fv] : *pv.as_table()) {
      const std::string field(fk.str());
      const std::string full = name + "." + field;
      if (field == "lower" || field == "upper") {
        if (!fv.is_number()) return fail(&fv, full, "expected a number in the parameter's unit");
        (field == "lower" ? pl.lower : pl.upper) = fv.value<double>();
      } else if (field == "unit") {
        if (!fv.is_string() || fv.value<std::string>()->empty()) {
          return fail(&fv, full, "expected the unit as stored in run_parameters.unit, e.g. \"g\"");
        }
        pl.unit = *fv.value<std::string>();
      } else {
        return fail(&fv, full, "unknown key (expected lower, upper, unit)");
      }
    }
    if (!pl.lower && !pl.upper) return fail(&pv, name, "give lower, upper or both");
    if (pl.unit.empty()) return fail(&pv, name + ".unit", "missing (expected e.g. unit = \"g\")");
    if (pl.lower && pl.upper && !(*pl.lower < *pl.upper)) {
      return fail(&pv, name, "lower must be below upper");
    }
    spec.limits[std::string(pk.str())] = pl;
  }
  return spec;
}

}  // namespace ats::app::trend

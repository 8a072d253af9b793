// cmd_trend_spec.hpp — spec-limit files per device model (fixtures/models/<model>.toml,
// format "ats-spec-limits/1", docs/spc.md) for the Cpk of `ats trend`.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace ats::app::trend {

struct ParameterLimits {
  std::optional<double> lower;  ///< LSL in `unit`
  std::optional<double> upper;  ///< USL in `unit`
  std::string unit;             ///< must equal run_parameters.unit of the series
};

struct SpecFile {
  std::filesystem::path path;
  std::string model;
  std::map<std::string, ParameterLimits> limits;  ///< by parameter name
};

/// Parse a spec file. On failure returns nullopt and sets `error` to one line
/// "FILE:LINE: key 'K': what was expected" (TOML syntax errors, missing/unknown
/// keys, a non-number limit, lower >= upper, no limit at all, missing unit).
std::optional<SpecFile> load_spec_file(const std::filesystem::path& path, std::string& error);

/// Where `auto` looks for <model>.toml: $ATS_MODELS_DIR if set, else the
/// repository's fixtures/models.
std::filesystem::path default_models_dir();

}  // namespace ats::app::trend

// rig.hpp — a plan fixture placed in a test's folder, and the virtual rig
// started in this process for it (stepped time unless asked otherwise).
#pragma once

#include "ats/station/rig/rig.hpp"
#include "ats/test/child.hpp"

#include <nlohmann/json.hpp>

#include <chrono>
#include <filesystem>
#include <optional>
#include <vector>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

namespace ats::test {

/// Copies the plan `fixture_plan` (relative to the repository, e.g.
/// "fixtures/plans/e2e-short.toml") to `dir`/plan.toml with every occurrence of
/// `link_dir` (the plan's pty folder, e.g. "/tmp/ats-rig-e2e") replaced by
/// `dir`, so tests running at once never share a device path; `edit` may change
/// the text further. Returns the new plan's path. Throws std::runtime_error when
/// the fixture cannot be read or the copy written.
std::filesystem::path place_plan(const std::filesystem::path& dir, std::string_view fixture_plan,
                                 std::string_view link_dir,
                                 const std::function<void(std::string&)>& edit = {});

struct RigStart {
  bool stepped = true;          ///< false: scaled time
  double time_scale = 600.0;    ///< scaled time only, sim s per wall s
  double initial_temp_c = NAN;  ///< overrides chamber.toml's start temperature when finite
};

/// Starts the virtual rig for the plan at `plan_path` on a free TCP port with
/// the parameters in fixtures/rig. On failure records a GoogleTest failure
/// with the plan's or the rig's message and returns null.
std::unique_ptr<station::VirtualRig> start_rig(const std::filesystem::path& plan_path, RigStart options = {});

/// `ats rig` as a child process (a rig a test can kill and start again).
struct RigProcess {
  Child child;
  nlohmann::json ready;  ///< its {"type":"rig_ready",…} line
  std::string chamber() const { return ready.value("chamber", ""); }
  int port() const { return ready.value("chamber_port", 0); }
};

/// Starts `ats rig --plan PLAN ARGS…` and waits for its rig_ready line (at
/// most `limit`). Records a GoogleTest failure (with the rig's output) and
/// returns nullopt when it does not come.
std::optional<RigProcess> spawn_rig(const std::filesystem::path& plan_path, const std::vector<std::string>& args,
                                    std::chrono::milliseconds limit = std::chrono::seconds(30));

}  // namespace ats::test

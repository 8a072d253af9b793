#include "ats/test/rig.hpp"

#include "ats/station/plan/plan.hpp"
#include "ats/test/files.hpp"

#include "ats/test/json_lines.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace ats::test {

std::filesystem::path place_plan(const std::filesystem::path& dir, std::string_view fixture_plan,
                                 std::string_view link_dir, const std::function<void(std::string&)>& edit) {
  std::string text = read_file(fixture(fixture_plan));
  replace_all(text, link_dir, dir.string());
  if (edit) edit(text);
  const auto path = dir / "plan.toml";
  write_file(path, text);
  return path;
}

std::unique_ptr<station::VirtualRig> start_rig(const std::filesystem::path& plan_path, RigStart options) {
  auto loaded = station::load_plan(plan_path);
  if (!loaded.ok()) {
    ADD_FAILURE() << "plan for the rig: "
                  << (loaded.errors.empty() ? plan_path.string() : station::format_plan_error(loaded.errors[0]));
    return nullptr;
  }
  station::RigOptions o;
  o.params_dir = station::default_rig_params_dir();
  o.stepped = options.stepped;
  o.time_scale = options.time_scale;
  o.initial_temp_c = options.initial_temp_c;
  o.plan = *loaded.plan;
  o.port = 0;
  auto rig = station::VirtualRig::start(o);
  if (!rig) {
    ADD_FAILURE() << "virtual rig: " << rig.error().message;
    return nullptr;
  }
  return std::move(rig).value();
}

std::optional<RigProcess> spawn_rig(const std::filesystem::path& plan_path, const std::vector<std::string>& args,
                                    std::chrono::milliseconds limit) {
  std::vector<std::string> all{"rig", "--plan", plan_path.string()};
  all.insert(all.end(), args.begin(), args.end());
  RigProcess rig{Child::spawn_ats(all), {}};
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (auto ready = last_json_line_where(rig.child.stdout_text(), "type", "rig_ready")) {
      rig.ready = *ready;
      return rig;
    }
    if (!rig.child.running()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ADD_FAILURE() << "ats rig did not get ready: " << rig.child.stdout_text() << rig.child.stderr_text();
  return std::nullopt;
}

}  // namespace ats::test

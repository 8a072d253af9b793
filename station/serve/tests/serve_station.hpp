// serve_station.hpp — a station for the tests and the bench of `ats serve`: the virtual
// rig (scaled time) serving a plan fixture, the plan as the plans folder holds it (its
// chamber port set to the rig's), and `ats serve` itself as a child process with the
// address and token it printed. Failures throw std::runtime_error with what happened
// (a test reports it, the bench exits with it).
#pragma once

#include "ats/station/rig/rig.hpp"
#include "ats/test/child.hpp"
#include "ats/test/files.hpp"
#include "ats/test/temp_dir.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>

namespace ats::station::serve::serve_station {

namespace fs = std::filesystem;

/// The rig for a copy of `fixture` whose device links live in `dir` (the fixture's
/// `link_dir` replaced), and that copy with the rig's port written to `plans / name`.
/// `edit` may change the plan text before anything starts.
struct RigPlan {
  std::unique_ptr<station::VirtualRig> rig;
  fs::path plan;  ///< plans / name
};

inline RigPlan start_rig_plan(const fs::path& dir, const fs::path& plans, const std::string& name, double time_scale,
                              const std::string& fixture = "fixtures/plans/ui-short.toml",
                              const std::string& link_dir = "/tmp/ats-rig-e2e",
                              const std::function<void(std::string&)>& edit = {}) {
  std::string text = test::read_file(test::fixture(fixture));
  test::replace_all(text, link_dir, dir.string());
  if (edit) edit(text);
  const fs::path rig_plan = dir / ("rig-" + name);
  test::write_file(rig_plan, text);
  auto loaded = station::load_plan(rig_plan);
  if (!loaded.ok()) throw std::runtime_error("plan for the rig: " + station::format_plan_error(loaded.errors.at(0)));
  station::RigOptions o;
  o.params_dir = station::default_rig_params_dir();
  o.stepped = false;
  o.time_scale = time_scale;
  o.plan = *loaded.plan;
  o.port = 0;
  auto rig = station::VirtualRig::start(o);
  if (!rig) throw std::runtime_error("virtual rig: " + rig.error().message);
  // The first `port = N` is the chamber's (the only section with a port).
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(R"(\n\s*port\s*=\s*(\d+))")))
    throw std::runtime_error(fixture + ": no chamber port line to point at the rig");
  text.replace(static_cast<std::size_t>(m.position(1)), static_cast<std::size_t>(m.length(1)),
               std::to_string(rig.value()->endpoints().chamber_port));
  fs::create_directories(plans);
  test::write_file(plans / name, text);
  return {std::move(rig).value(), plans / name};
}

/// `ats serve --listen 127.0.0.1:0` on `db` and `plans`, once it printed its address.
struct ServeProcess {
  std::optional<test::Child> child;
  int port = 0;
  std::string token;

  static ServeProcess start(const fs::path& db, const fs::path& plans) {
    ServeProcess s;
    s.child.emplace(test::Child::spawn_ats({"serve", "--db", db.string(), "--listen", "127.0.0.1:0", "--plans", plans.string()}));
    const std::regex url(R"(ats serve: http://127\.0\.0\.1:(\d+)/)"), tok(R"(token: ([0-9a-f]{32}))");
    for (int i = 0; i < 600; ++i) {
      const std::string out = s.child->stdout_text();
      std::smatch m, t;
      if (std::regex_search(out, m, url) && std::regex_search(out, t, tok)) {
        s.port = std::stoi(m[1]);
        s.token = t[1];
        return s;
      }
      if (!s.child->running()) throw std::runtime_error("ats serve ended: " + s.child->stderr_text());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    throw std::runtime_error("ats serve printed no address: " + s.child->stdout_text());
  }

  httplib::Client client() const {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(120, 0);
    return c;
  }
  /// GET path as JSON (null when the request failed or the body is not JSON).
  nlohmann::json get(const std::string& path) const {
    auto r = client().Get(path.c_str());
    return r ? nlohmann::json::parse(r->body, nullptr, false) : nlohmann::json();
  }
  httplib::Result post(const std::string& path, const nlohmann::json& body, bool with_token = true) const {
    httplib::Headers h;
    if (with_token) h.emplace("X-ATS-Token", token);
    return client().Post(path.c_str(), h, body.dump(), "application/json");
  }
  /// The serials, operator and lot for a plan of the ui-short kind (two slots).
  static nlohmann::json start_body(const std::string& plan, const std::string& serial1, const std::string& serial2) {
    return {{"plan", plan}, {"serials", {serial1, serial2}}, {"operator", "Test Operator"}, {"lot", "LOT-T"}};
  }
};

}  // namespace ats::station::serve::serve_station

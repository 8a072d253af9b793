// api_routes.cpp — the JSON API and the Server-Sent Events of a run (server.hpp).
#include "ats/db/repository.hpp"
#include "ats/station/plan/plan_json.hpp"
#include "ats/station/run/version.hpp"
#include "ats/station/serve/history.hpp"
#include "ats/station/serve/run_leases.hpp"
#include "ats/station/serve/start_form.hpp"
#include "server_state.hpp"

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>

namespace ats::station::serve {

using nlohmann::json;

namespace {

/// How long an event stream may stay silent before a comment line keeps it open
/// (and finds out whether the browser is still there).
constexpr std::chrono::seconds kKeepAlive{15};
/// EventSource waits this long before reconnecting, ms.
constexpr int kRetryMs = 2000;

StartForm form_of(const json& body) {
  StartForm f;
  if (body.contains("serials") && body["serials"].is_array())
    for (const auto& s : body["serials"]) f.serials.push_back(s.is_string() ? s.get<std::string>() : "");
  f.operator_name = body.value("operator", "");
  f.lot = body.value("lot", "");
  return f;
}

/// Every value of `key` in the query of `target`, in order, repeats kept. httplib 0.11's
/// parsed parameters drop a key=value pair already seen, so a serial typed into two
/// slots would vanish from the check instead of being reported as a duplicate.
std::vector<std::string> query_values(const std::string& target, std::string_view key) {
  std::vector<std::string> out;
  const auto q = target.find('?');
  if (q == std::string::npos) return out;
  std::string_view rest = std::string_view(target).substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    rest = amp == std::string_view::npos ? std::string_view() : rest.substr(amp + 1);
    const auto eq = pair.find('=');
    if (httplib::detail::decode_url(std::string(pair.substr(0, eq)), true) != key) continue;
    out.push_back(eq == std::string_view::npos ? "" : httplib::detail::decode_url(std::string(pair.substr(eq + 1)), true));
  }
  return out;
}

StartForm form_of(const httplib::Request& req) {
  StartForm f;
  f.serials = query_values(req.target, "serial");
  f.operator_name = req.get_param_value("operator");
  f.lot = req.get_param_value("lot");
  return f;
}

json form_result_json(const PreparedPlan& p) {
  json fields = json::array();
  for (const auto& e : p.field_errors) fields.push_back({{"field", e.field}, {"message", e.message}});
  json plan_errors = plan_errors_to_json(p.plan_errors);
  for (std::size_t i = 0; i < p.plan_errors.size(); ++i) plan_errors[i]["text"] = format_plan_error(p.plan_errors[i]);
  return {{"ok", p.ok()}, {"field_errors", fields}, {"plan_errors", plan_errors}};
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// The plan named in the route, applied to the form; nullopt (and a reply) when the
/// plan does not exist.
std::optional<PreparedPlan> prepare(const ServerState& state, const std::string& name, const StartForm& form,
                                    httplib::Response& res) {
  auto path = plan_path_in(state.options.plans_dir, name);
  if (!path) {
    reply_error(res, 404, path.error().message);
    return std::nullopt;
  }
  return apply_start_form(read_text(path.value()), path.value(), form);
}

void stream_run(ServerState& state, db::RowId id, httplib::Response& res) {
  res.set_header("X-Accel-Buffering", "no");
  auto sub = state.supervisor->subscribe(id);
  if (!sub) {  // not live: the stored run, once, then the stream ends
    auto db = open_store(state, res);
    if (!db) return;
    auto snap = snapshot_of_stored_run(*db, id);
    if (!snap) return reply_error(res, status_for(snap.error()), snap.error().message);
    res.set_content("retry: " + std::to_string(kRetryMs) + "\n\n" + sse_frame("snapshot", snap.value()) +
                        sse_frame("ended", {{"status", snap.value()["run"]["status"]}, {"why", "not live"}}),
                    "text/event-stream");
    return;
  }
  auto subscriber = sub->second;
  auto first = std::make_shared<bool>(true);
  res.set_chunked_content_provider(
      "text/event-stream",
      [subscriber, first](std::size_t, httplib::DataSink& sink) {
        if (*first) {
          *first = false;
          const std::string retry = "retry: " + std::to_string(kRetryMs) + "\n\n";
          if (!sink.write(retry.data(), retry.size())) return false;
        }
        auto frames = subscriber->wait(kKeepAlive);
        if (!frames) {
          sink.done();
          return true;
        }
        if (frames->empty()) {
          static constexpr char kPing[] = ": keep-alive\n\n";
          return sink.write(kPing, sizeof kPing - 1);
        }
        for (const auto& f : *frames)
          if (!sink.write(f.data(), f.size())) return false;
        return true;
      },
      [subscriber](bool) { subscriber->close(); });
}

}  // namespace

void add_api_routes(httplib::Server& http, ServerState& state) {
  http.Get("/api/status", [&state](const httplib::Request&, httplib::Response& res) {
    reply_json(res, 200, {{"software_version", station::software_version()},
                          {"db", std::filesystem::absolute(state.options.db_path).string()},
                          {"plans_dir", std::filesystem::absolute(state.options.plans_dir).string()},
                          {"token_header", "X-ATS-Token"},
                          {"live", state.supervisor->live_runs()}});
  });
  http.Get("/api/live", [&state](const httplib::Request&, httplib::Response& res) {
    auto db = open_store(state, res);
    if (!db) return;
    const double now = db::unix_now_s();
    auto leased = leased_runs(*db, now);
    if (!leased) return reply_error(res, status_for(leased.error()), leased.error().message);
    json interrupted = json::array();
    for (const auto& s : leased.value().stale) interrupted.push_back(interrupted_json(*db, s, now));
    reply_json(res, 200, {{"runs", state.supervisor->live_runs()}, {"interrupted", interrupted}});
  });

  // ---- plans ----------------------------------------------------------------------------
  http.Get("/api/plans", [&state](const httplib::Request&, httplib::Response& res) {
    auto plans = list_plans(state.options.plans_dir);
    if (!plans) return reply_error(res, 500, plans.error().message);
    json out = json::array();
    for (const auto& p : plans.value())
      out.push_back({{"name", p.name}, {"title", p.title}, {"ok", p.ok}, {"error_count", p.error_count}});
    reply_json(res, 200, {{"dir", std::filesystem::absolute(state.options.plans_dir).string()}, {"plans", out}});
  });
  http.Get(R"(/api/plans/([^/]+))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto path = plan_path_in(state.options.plans_dir, req.matches[1].str());
    if (!path) return reply_error(res, 404, path.error().message);
    const PlanEntry entry{req.matches[1].str(), path.value(), "", false, 0};
    json out = plan_details_json(entry, state.checks);
    if (out.value("ok", false)) {
      const auto loaded = load_plan(path.value());
      out["busy"] = loaded.ok() ? state.supervisor->busy_with(resources_of(*loaded.plan)) : "";
    }
    reply_json(res, 200, out);
  });
  http.Get(R"(/api/plans/([^/]+)/check)", [&state](const httplib::Request& req, httplib::Response& res) {
    auto prepared = prepare(state, req.matches[1].str(), form_of(req), res);
    if (prepared) reply_json(res, 200, form_result_json(*prepared));
  });

  // ---- runs -----------------------------------------------------------------------------
  http.Post("/api/runs", [&state](const httplib::Request& req, httplib::Response& res) {
    auto body = json_body(req, res);
    if (!body) return;
    const std::string name = body->value("plan", "");
    auto prepared = prepare(state, name, form_of(*body), res);
    if (!prepared) return;
    if (!prepared->ok()) return reply_error(res, 422, "the plan does not validate with these values", form_result_json(*prepared));
    const Plan& plan = *prepared->plan;
    if (const std::string busy = state.supervisor->busy_with(resources_of(plan)); !busy.empty())
      return reply_error(res, 409, busy);
    auto started = state.supervisor->start(plan, name, plan.operator_name, client_of(req));
    if (!started) {
      const bool busy = !state.supervisor->busy_with(resources_of(plan)).empty() &&
                        started.error().message.find(" is in use by ") != std::string::npos;
      return reply_error(res, busy ? 409 : 502, started.error().message);
    }
    const StartedRun& s = started.value();
    reply_json(res, 201, {{"run_id", s.run_id}, {"guid", s.guid}, {"launch", s.launch_id}, {"pid", s.pid},
                          {"page", "/runs/" + std::to_string(s.run_id)}});
  });
  http.Post(R"(/api/runs/(\d+)/(pause|resume|abort))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto body = json_body(req, res);
    if (!body) return;
    const std::string by = trim_field(body->value("by", ""));
    if (by.empty() || by.size() > kMaxFieldBytes)
      return reply_error(res, 400, "say who you are: \"by\" must be a name of 1…" + std::to_string(kMaxFieldBytes) + " bytes");
    const db::RowId id = id_of(req.matches[1]);
    const std::string what = req.matches[2];
    const std::optional<RunAction> action = parse_run_action(what);
    if (!action) return reply_error(res, 404, "no run action \"" + what + "\": expected pause, resume or abort");
    if (!state.supervisor->is_live(id)) return reply_error(res, 409, "run " + std::to_string(id) + " is not live in this ats serve");
    if (auto st = state.supervisor->act(id, *action, by, client_of(req)); !st) return reply_error(res, 409, st.error().message);
    reply_json(res, 202, {{"run_id", id}, {"requested", what}, {"by", by}});
  });
  http.Get("/api/runs", [&state](const httplib::Request& req, httplib::Response& res) {
    RunFilter f;
    f.status = req.get_param_value("status");
    f.plan = req.get_param_value("plan");
    f.serial = req.get_param_value("serial");
    f.lot = req.get_param_value("lot");
    f.from_date = req.get_param_value("from");
    f.to_date = req.get_param_value("to");
    if (req.has_param("limit")) {
      const std::string l = req.get_param_value("limit");
      f.limit = l.size() <= 4 && !l.empty() && l.find_first_not_of("0123456789") == std::string::npos ? std::stoi(l) : -1;
    }
    auto db = open_store(state, res);
    if (!db) return;
    auto out = list_runs_json(*db, f);
    if (!out) return reply_error(res, status_for(out.error()), out.error().message);
    auto leased = leased_runs(*db, db::unix_now_s());
    if (!leased) return reply_error(res, status_for(leased.error()), leased.error().message);
    std::set<db::RowId> dead;
    for (const auto& s : leased.value().stale) dead.insert(s.run_id);
    for (auto& r : out.value()["runs"]) {
      const db::RowId id = r["run_id"].get<db::RowId>();
      r["live"] = state.supervisor->is_live(id);
      if (!r["live"].get<bool>() && r["status"] == "running" && dead.contains(id)) show_interrupted(r);
    }
    reply_json(res, 200, out.value());
  });
  http.Get(R"(/api/runs/(\d+))", [&state](const httplib::Request& req, httplib::Response& res) {
    const db::RowId id = id_of(req.matches[1]);
    if (auto live = state.supervisor->live_snapshot(id)) return reply_json(res, 200, *live);
    auto db = open_store(state, res);
    if (!db) return;
    auto snap = snapshot_of_stored_run(*db, id);
    if (!snap) return reply_error(res, status_for(snap.error()), snap.error().message);
    reply_json(res, 200, snap.value());
  });
  http.Get(R"(/api/runs/(\d+)/stream)", [&state](const httplib::Request& req, httplib::Response& res) {
    stream_run(state, id_of(req.matches[1]), res);
  });

  // ---- devices --------------------------------------------------------------------------
  http.Get(R"(/api/devices/([^/]+))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto db = open_store(state, res);
    if (!db) return;
    auto out = device_json(*db, req.matches[1].str());
    if (!out) return reply_error(res, status_for(out.error()), out.error().message);
    reply_json(res, 200, out.value());
  });
  http.Get(R"(/api/devices/([^/]+)/compare)", [&state](const httplib::Request& req, httplib::Response& res) {
    const std::string a = req.get_param_value("a"), b = req.get_param_value("b");
    const auto digits = [](const std::string& s) {
      return !s.empty() && s.size() <= 15 && s.find_first_not_of("0123456789") == std::string::npos;
    };
    if (!digits(a) || !digits(b)) return reply_error(res, 400, "compare needs two run ids: ?a=ID&b=ID");
    auto db = open_store(state, res);
    if (!db) return;
    auto out = compare_json(*db, req.matches[1].str(), id_of(a), id_of(b));
    if (!out) return reply_error(res, status_for(out.error()), out.error().message);
    reply_json(res, 200, out.value());
  });
}

}  // namespace ats::station::serve

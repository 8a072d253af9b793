// server_state.hpp — what the route handlers share (private to the server's sources).
#pragma once

#include "ats/db/database.hpp"
#include "ats/station/serve/plan_catalog.hpp"
#include "ats/station/serve/server.hpp"
#include "ats/station/serve/supervisor.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <string>

namespace ats::station::serve {

struct ServerState {
  ServerOptions options;
  std::string token;
  std::filesystem::path token_file;
  std::unique_ptr<Supervisor> supervisor;
  PlanCheckCache checks;
};

/// Pages, assets, reports and exports.
void add_page_routes(httplib::Server& http, ServerState& state);
/// The JSON API and the event streams.
void add_api_routes(httplib::Server& http, ServerState& state);

// ---- small helpers for handlers ------------------------------------------------

/// JSON body with `status`.
void reply_json(httplib::Response& res, int status, const nlohmann::json& body);
/// {"error": message, …extra} with `status`.
void reply_error(httplib::Response& res, int status, const std::string& message,
                 const nlohmann::json& extra = nlohmann::json::object());
/// HTTP status for a store error: not_found 404, invalid_argument 400, else 500.
int status_for(const db::Error& e);
/// The request's JSON object body; nullopt (and a 400 reply) when it is not one.
std::optional<nlohmann::json> json_body(const httplib::Request& req, httplib::Response& res);
/// The database opened for one request (a connection belongs to one thread);
/// nullopt (and a 500 reply naming the file) when it cannot be opened.
std::optional<db::Database> open_store(const ServerState& state, httplib::Response& res);
/// The id in a route's (\d+) group; -1 (no such row) when it has too many digits.
db::RowId id_of(const std::string& digits);
/// "ADDRESS:PORT" of the client.
std::string client_of(const httplib::Request& req);

}  // namespace ats::station::serve

#include "ats/station/serve/server.hpp"

#include "ats/station/serve/access_token.hpp"
#include "server_state.hpp"

#include <atomic>
#include <set>
#include <thread>

namespace ats::station::serve {

namespace fs = std::filesystem;
using nlohmann::json;
using thermal::fatal;

namespace {

constexpr int kHttpThreads = 32;  // each watching browser holds one (its event stream)
constexpr std::string_view kTokenHeader = "X-ATS-Token";

bool is_json_request(const httplib::Request& req) {
  const std::string type = req.get_header_value("Content-Type");
  return type == "application/json" || type.starts_with("application/json;");
}

}  // namespace

thermal::Result<ListenAddress> parse_listen(std::string_view text) {
  const std::string expected = "--listen " + std::string(text) + ": expected HOST:PORT, e.g. 127.0.0.1:8470";
  ListenAddress a;
  std::string_view port;
  if (text.starts_with('[')) {
    const auto close = text.find("]:");
    if (close == std::string_view::npos) return fatal(expected);
    a.host = std::string(text.substr(1, close - 1));
    port = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string_view::npos || text.find(':') != colon) return fatal(expected);
    a.host = std::string(text.substr(0, colon));
    port = text.substr(colon + 1);
  }
  if (a.host.empty() || port.empty() || port.size() > 5) return fatal(expected);
  int p = 0;
  for (char c : port) {
    if (c < '0' || c > '9') return fatal(expected);
    p = p * 10 + (c - '0');
  }
  if (p > 65535) return fatal("--listen " + std::string(text) + ": port " + std::string(port) + " is above 65535");
  a.port = p;
  return a;
}

bool is_loopback(std::string_view host) { return host == "localhost" || host == "::1" || host.starts_with("127."); }

void reply_json(httplib::Response& res, int status, const json& body) {
  res.status = status;
  res.set_content(body.dump(-1, ' ', false, json::error_handler_t::replace), "application/json");
}

void reply_error(httplib::Response& res, int status, const std::string& message, const json& extra) {
  json body = extra;
  body["error"] = message;
  reply_json(res, status, body);
}

int status_for(const db::Error& e) {
  if (e.code == db::ErrorCode::not_found) return 404;
  if (e.code == db::ErrorCode::invalid_argument) return 400;
  return 500;
}

std::optional<json> json_body(const httplib::Request& req, httplib::Response& res) {
  json j = json::parse(req.body, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) {
    reply_error(res, 400, "the request body must be a JSON object");
    return std::nullopt;
  }
  return j;
}

std::optional<db::Database> open_store(const ServerState& state, httplib::Response& res) {
  auto db = db::Database::open(state.options.db_path);
  if (!db) {
    reply_error(res, 500, db.error().message);
    return std::nullopt;
  }
  return std::move(db).value();
}

db::RowId id_of(const std::string& digits) {
  return digits.size() > 15 ? -1 : static_cast<db::RowId>(std::stoll(digits));
}

std::string client_of(const httplib::Request& req) { return req.remote_addr + ":" + std::to_string(req.remote_port); }

struct Server::Impl {
  httplib::Server http;
  ServerState state;
  ListenAddress bound;
  std::set<std::string> allowed_hosts;  ///< Host header values accepted on a loopback address
  std::vector<std::string> notes;
  std::atomic<bool> running{false}, stop_requested{false};

  /// Before every route: the Host check, and the token for every request that acts.
  httplib::Server::HandlerResponse guard(const httplib::Request& req, httplib::Response& res) {
    if (!allowed_hosts.empty() && !allowed_hosts.contains(req.get_header_value("Host"))) {
      reply_error(res, 403, "unexpected Host header '" + req.get_header_value("Host") + "': this server answers on " +
                                "http://" + bound.host + ":" + std::to_string(bound.port) + "/ only");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (req.method == "GET" || req.method == "HEAD") return httplib::Server::HandlerResponse::Unhandled;
    if (!token_matches(state.token, req.get_header_value(std::string(kTokenHeader).c_str()))) {
      reply_error(res, 401, "this action needs the token ats serve printed at start-up (header X-ATS-Token; also in " +
                                state.token_file.string() + ")");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!is_json_request(req)) {
      reply_error(res, 415, "send the request body as application/json");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }
};

Server::Server() : impl_(std::make_unique<Impl>()) {}
Server::~Server() {
  if (impl_ && impl_->state.supervisor) impl_->state.supervisor->close_subscribers();
}

thermal::Result<std::unique_ptr<Server>> Server::open(ServerOptions options) {
  std::error_code ec;
  if (!fs::is_directory(options.plans_dir, ec)) return fatal("--plans " + options.plans_dir.string() + ": not a folder");
  std::unique_ptr<Server> s(new Server());
  Impl& impl = *s->impl_;
  ServerState& st = impl.state;
  SupervisorOptions so;
  so.db_path = options.db_path;
  so.ats_program = options.ats_program;
  so.db_poll = options.db_poll;
  auto sup = Supervisor::open(so);
  if (!sup) return std::unexpected(sup.error());
  st.supervisor = std::move(sup).value();
  st.token_file = st.supervisor->options().state_dir / "token";
  auto token = load_or_create_token(st.token_file);
  if (!token) return std::unexpected(token.error());
  st.token = token.value();
  st.options = options;
  impl.notes = st.supervisor->reattach();

  impl.http.new_task_queue = [] { return new httplib::ThreadPool(kHttpThreads); };
  impl.http.set_default_headers({{"X-Content-Type-Options", "nosniff"},
                                 {"Referrer-Policy", "no-referrer"},
                                 {"X-Frame-Options", "DENY"},
                                 {"Cache-Control", "no-store"}});
  impl.http.set_pre_routing_handler([&impl](const httplib::Request& req, httplib::Response& res) { return impl.guard(req, res); });
  add_page_routes(impl.http, st);
  add_api_routes(impl.http, st);

  const int port = options.listen.port == 0 ? impl.http.bind_to_any_port(options.listen.host)
                                            : (impl.http.bind_to_port(options.listen.host, options.listen.port)
                                                   ? options.listen.port
                                                   : -1);
  if (port <= 0)
    return fatal(options.listen.host + ":" + std::to_string(options.listen.port) +
                 ": cannot listen (address in use, or not an address of this machine?)");
  impl.bound = {options.listen.host, port};
  if (is_loopback(options.listen.host)) {
    const std::string p = ":" + std::to_string(port);
    const std::string host = options.listen.host.find(':') != std::string::npos ? "[" + options.listen.host + "]"
                                                                                 : options.listen.host;
    impl.allowed_hosts = {host + p, "localhost" + p, "127.0.0.1" + p, "[::1]" + p};
  }
  return s;
}

int Server::port() const { return impl_->bound.port; }
std::string Server::url() const {
  const std::string& h = impl_->bound.host;
  return "http://" + (h.find(':') != std::string::npos ? "[" + h + "]" : h) + ":" + std::to_string(port()) + "/";
}
const std::string& Server::token() const { return impl_->state.token; }
const fs::path& Server::token_file() const { return impl_->state.token_file; }
const std::vector<std::string>& Server::startup_notes() const { return impl_->notes; }

void Server::run() {
  impl_->running.store(true);
  if (!impl_->stop_requested.load()) impl_->http.listen_after_bind();
  impl_->running.store(false);
}

void Server::stop() {
  impl_->stop_requested.store(true);
  impl_->state.supervisor->close_subscribers();
  // run() may be between its check and the start of listening: let it start, then stop it.
  for (int i = 0; i < 1000 && impl_->running.load() && !impl_->http.is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  impl_->http.stop();
}

}  // namespace ats::station::serve

// server.hpp — `ats serve`: the operator's station page and its JSON API over HTTP
// (cpp-httplib), on top of the supervisor (supervisor.hpp).
//
// Safe by default:
//   * it listens on 127.0.0.1 unless told otherwise; on a loopback address it only
//     answers requests whose Host header names that address (or localhost), so a
//     web page elsewhere cannot reach it through DNS rebinding;
//   * every GET reads and never changes anything: anyone who can reach the server
//     can watch; every POST acts (start, pause, resume, abort) and needs the token
//     (access_token.hpp) in the header X-ATS-Token and a JSON body
//     (Content-Type: application/json) — a cross-site form or script can send
//     neither without a CORS preflight, which is never granted; no cookie is used;
//   * the pages load nothing from another origin (Content-Security-Policy
//     default-src 'self'): the charts are uPlot compiled in from npm.
//
// Routes (docs/station-ui.md has the whole list with examples):
//   pages   /  /start/PLAN  /runs/ID  /history  /devices/SN  /devices/SN/compare?a=&b=
//           (one page, index.html; its script draws the view from the path)
//   assets  /assets/NAME (web/*, uplot.js, uplot.css)
//   reports /reports/run/ID, /reports/device/SN (ats report, built on request)
//   exports /exports/ID (an exported coefficient set's bytes)
//   API     GET  /api/status  /api/plans  /api/plans/NAME  /api/plans/NAME/check?…
//                /api/live  /api/runs?…  /api/runs/ID  /api/runs/ID/stream (SSE)
//                /api/devices/SN  /api/devices/SN/compare?a=&b=
//           POST /api/runs  /api/runs/ID/pause  /api/runs/ID/resume  /api/runs/ID/abort
#pragma once

#include "ats/thermal/error.hpp"

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace ats::station::serve {

struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 8470;  ///< 0: any free port (tests)
};

/// "HOST:PORT" ("127.0.0.1:8470", "0.0.0.0:80", "[::1]:8470", "localhost:0"). Fails
/// (fatal) with what was expected.
[[nodiscard]] thermal::Result<ListenAddress> parse_listen(std::string_view text);
/// 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(std::string_view host);

struct ServerOptions {
  std::filesystem::path db_path;
  std::filesystem::path plans_dir;
  ListenAddress listen;
  std::filesystem::path ats_program;  ///< the `ats` executable runs are started with
  std::chrono::milliseconds db_poll{500};
};

class Server {
 public:
  /// Makes or reads the token, opens the supervisor, re-attaches to the runs still
  /// going, binds the address. Fails (fatal) naming the database, token file, plans
  /// folder or address ("127.0.0.1:8470: cannot listen (address in use?)").
  [[nodiscard]] static thermal::Result<std::unique_ptr<Server>> open(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;             // owns the listening socket and the supervisor
  Server& operator=(const Server&) = delete;

  int port() const;                                  ///< the bound port
  std::string url() const;                           ///< "http://HOST:PORT/"
  const std::string& token() const;
  const std::filesystem::path& token_file() const;
  const std::vector<std::string>& startup_notes() const;  ///< re-attached runs, skipped records

  /// Serve until stop() (blocks the calling thread).
  void run();
  /// Stop serving (any thread, once run() has started or before). Runs go on.
  void stop();

 private:
  struct Impl;
  Server();
  std::unique_ptr<Impl> impl_;
};

}  // namespace ats::station::serve

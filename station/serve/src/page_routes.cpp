// page_routes.cpp — the page, its assets, the reports and the exported blobs.
#include "ats/db/statement.hpp"
#include "ats/reports/device_report.hpp"
#include "ats/reports/html_page.hpp"
#include "ats/reports/html_assets.hpp"
#include "ats/reports/run_report.hpp"
#include "ats/station/serve/web_assets.hpp"
#include "server_state.hpp"

namespace ats::station::serve {

namespace {

// The application page: its own scripts and styles only, data from its own origin.
constexpr const char* kAppPolicy =
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data:; "
    "connect-src 'self'; frame-ancestors 'none'; base-uri 'none'; form-action 'none'";
// A report (ats report): one file with its script inline; it may load nothing at all.
constexpr const char* kReportPolicy =
    "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:; "
    "frame-ancestors 'none'; base-uri 'none'; form-action 'none'";

void send_index(httplib::Response& res) {
  const auto page = find_web_file("index.html");
  res.set_header("Content-Security-Policy", kAppPolicy);
  res.set_content(std::string(page ? page->bytes : "index.html missing from the build"), "text/html; charset=utf-8");
}

void send_report(httplib::Response& res, db::Result<std::string> html) {
  if (!html) {
    res.status = status_for(html.error());
    res.set_content("<!doctype html><title>ATS</title><p>" + reports::html_escape(html.error().message) + "</p>",
                    "text/html; charset=utf-8");
    return;
  }
  res.set_header("Content-Security-Policy", kReportPolicy);
  res.set_content(std::move(html).value(), "text/html; charset=utf-8");
}

}  // namespace

void add_page_routes(httplib::Server& http, ServerState& state) {
  for (const char* page : {"/", R"(/start/[^/]+)", R"(/runs/\d+)", "/history", R"(/devices/[^/]+)", R"(/devices/[^/]+/compare)"})
    http.Get(page, [](const httplib::Request&, httplib::Response& res) { send_index(res); });
  // Browsers ask for an icon on every page (the reports name none).
  http.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });

  http.Get(R"(/assets/([^/]+))", [](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.matches[1];
    if (name == "uplot.js") return res.set_content(std::string(reports::uplot_js()), "text/javascript; charset=utf-8");
    if (name == "uplot.css") return res.set_content(std::string(reports::uplot_css()), "text/css; charset=utf-8");
    const auto file = find_web_file(name);
    if (!file || name == "index.html") return reply_error(res, 404, "no asset " + name);
    res.set_content(std::string(file->bytes), std::string(content_type_for(name)));
  });

  http.Get(R"(/reports/run/(\d+))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto db = open_store(state, res);
    if (!db) return;
    auto rep = reports::build_run_report(*db, id_of(req.matches[1]));
    send_report(res, rep ? db::Result<std::string>(std::move(rep.value().html)) : std::unexpected(rep.error()));
  });
  http.Get(R"(/reports/device/([^/]+))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto db = open_store(state, res);
    if (!db) return;
    auto rep = reports::build_device_report(*db, std::string(req.matches[1]));
    send_report(res, rep ? db::Result<std::string>(std::move(rep.value().html)) : std::unexpected(rep.error()));
  });

  http.Get(R"(/exports/(\d+))", [&state](const httplib::Request& req, httplib::Response& res) {
    auto db = open_store(state, res);
    if (!db) return;
    auto st = db::Statement::prepare(*db, "SELECT c.blob, c.format, c.fit_id, d.serial FROM coefficient_sets c "
                                          "JOIN devices d ON d.id = c.device_id WHERE c.id = ?1");
    if (!st) return reply_error(res, 500, st.error().message);
    st.value().bind(1, id_of(req.matches[1]));
    if (!st.value().step_row())
      return reply_error(res, 404, "no exported coefficient set " + std::string(req.matches[1]));
    std::string serial;
    for (char c : st.value().column_text(3)) serial += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
    res.set_header("Content-Disposition", "attachment; filename=\"" + serial + "-fit" +
                                              std::to_string(st.value().column_int(2)) + ".bin\"");
    res.set_content(st.value().column_blob_string(0), "application/octet-stream");
  });
}

}  // namespace ats::station::serve

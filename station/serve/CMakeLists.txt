# ats_station_serve — the operator's station web UI behind `ats serve`: the HTTP
# server (cpp-httplib), the run supervisor (one `ats run --json` child per chamber),
# the JSON API, Server-Sent Events, and the embedded pages of web/.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
ats_library(station_serve DEPS ats_station_jobs ats_station_run ats_station_plan ats_reports ats_db ats_fit ats_thermal
            nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus PkgConfig::HTTPLIB Threads::Threads
            TEST_DEPS ats_station_rig)

# The pages (web/*.html, *.js, *.css) and uPlot (from reports/web, pinned by npm) are
# compiled into the library, so `ats serve` needs no files at run time and no network.
file(GLOB ATS_SERVE_WEB_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/*)
set(ATS_SERVE_WEB_CPP ${CMAKE_BINARY_DIR}/generated/ats_serve_web.cpp)
add_custom_command(
  OUTPUT ${ATS_SERVE_WEB_CPP}
  COMMAND ${CMAKE_COMMAND} "-DFILES=${ATS_SERVE_WEB_FILES}" -DOUT=${ATS_SERVE_WEB_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${ATS_SERVE_WEB_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake ${ATS_SOURCE_DIR}/cmake/embed_bytes.cmake
  COMMENT "Embedding the ats serve pages"
  VERBATIM)
target_sources(ats_station_serve PRIVATE ${ATS_SERVE_WEB_CPP})

# cpp-httplib includes <resolv.h>, whose `_res` macro breaks the Eigen headers parsed after
# it in a unity batch (ats_source_batches): the files that include it compile on their own.
set_source_files_properties(src/api_routes.cpp src/page_routes.cpp src/server.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

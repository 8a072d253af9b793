# The one executable: `ats` with subcommands. Each subcommand lives in its own
# station/app/cmd_*.cpp and registers itself (see command_registry.hpp).
file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ats ${app_srcs})
target_link_libraries(ats PRIVATE ats_station_serve ats_station_jobs ats_station_run ats_station_rig
                      ats_station_plan ats_reports ats_db_central ats_db ats_fit ats_thermal ats_input CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(ats PRIVATE ATS_SOURCE_DIR="${ATS_SOURCE_DIR}")
# Every subcommand file parses CLI11 and most nlohmann-json: parse them once.
target_precompile_headers(ats PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp> <string> <vector>)
# The web UI's tests start `ats serve` and, through it, `ats run`.
if(TARGET ats_station_serve_tests)
  add_dependencies(ats_station_serve_tests ats)
endif()

ats_library(reports DEPS ats_db ats_fit ats_input nlohmann_json::nlohmann_json)

# --- Firmware C99 reference (reports/firmware/ats_coeff.{h,c}) ---------------------------
# Static library used by the tests, the emulated unit and anyone who wants the reference.
add_library(ats_coeff_c STATIC firmware/ats_coeff.c)
target_include_directories(ats_coeff_c PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/firmware)
set_target_properties(ats_coeff_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(ats_coeff_c PRIVATE -pedantic -Werror)

# Separate target proving the reference compiles exactly as firmware engineers will build it:
#   cc -std=c99 -Wall -Wextra -pedantic -Werror (built by `all`, so a regression fails the build).
add_library(ats_coeff_c99_strict OBJECT firmware/ats_coeff.c)
set_target_properties(ats_coeff_c99_strict PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON
                                                      C_EXTENSIONS OFF)
target_compile_options(ats_coeff_c99_strict PRIVATE -std=c99 -Wall -Wextra -pedantic -Werror)

# The firmware residual (firmware_residual.cpp) runs the C reference itself.
target_link_libraries(ats_reports PRIVATE ats_coeff_c)
if(TARGET ats_reports_tests)
  target_link_libraries(ats_reports_tests PRIVATE ats_coeff_c)
endif()

# --- Tools --------------------------------------------------------------------------------
# ats_emulated_unit: a unit serving the coefficient service protocol on a pty (C, POSIX).
add_executable(ats_emulated_unit tools/ats_emulated_unit.c)
set_target_properties(ats_emulated_unit PROPERTIES C_STANDARD 99 C_EXTENSIONS OFF)
target_compile_definitions(ats_emulated_unit PRIVATE _DEFAULT_SOURCE)
target_compile_options(ats_emulated_unit PRIVATE -pedantic -Werror)
target_link_libraries(ats_emulated_unit PRIVATE ats_coeff_c util)

# ats_blob_tool: JSON CoefficientSet -> blob, C header, expected compensations, annotated dump.
add_executable(ats_blob_tool tools/ats_blob_tool.cpp)
target_link_libraries(ats_blob_tool PRIVATE ats_reports CLI11::CLI11)

# The benchmark compares the C reference with the C++ model (reports/bench/coeff_bench.cpp).
if(TARGET coeff_bench)
  target_link_libraries(coeff_bench PRIVATE ats_coeff_c)
endif()

# --- Charting library embedded into HTML reports (html_assets.hpp) ------------------------
# uPlot is installed from npm by scripts/setup (pinned in reports/web/package-lock.json) and
# compiled into ats_reports as byte arrays, so a report is one offline file.
set(ATS_UPLOT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web/node_modules/uplot)
foreach(asset dist/uPlot.iife.min.js dist/uPlot.min.css package.json)
  if(NOT EXISTS ${ATS_UPLOT_DIR}/${asset})
    message(FATAL_ERROR "HTML report assets missing: ${ATS_UPLOT_DIR}/${asset} not found. "
                        "Run scripts/setup (it runs `npm ci` in reports/web) and configure again.")
  endif()
endforeach()
set(ATS_REPORT_ASSETS_CPP ${CMAKE_BINARY_DIR}/generated/ats_report_assets.cpp)
add_custom_command(
  OUTPUT ${ATS_REPORT_ASSETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DJS=${ATS_UPLOT_DIR}/dist/uPlot.iife.min.js
          -DCSS=${ATS_UPLOT_DIR}/dist/uPlot.min.css -DPACKAGE_JSON=${ATS_UPLOT_DIR}/package.json
          -DOUT=${ATS_REPORT_ASSETS_CPP} -P ${ATS_SOURCE_DIR}/cmake/embed_assets.cmake
  DEPENDS ${ATS_UPLOT_DIR}/dist/uPlot.iife.min.js ${ATS_UPLOT_DIR}/dist/uPlot.min.css
          ${ATS_UPLOT_DIR}/package.json ${ATS_SOURCE_DIR}/cmake/embed_assets.cmake ${ATS_SOURCE_DIR}/cmake/embed_bytes.cmake
  COMMENT "Embedding uPlot into ats_reports"
  VERBATIM)
target_sources(ats_reports PRIVATE ${ATS_REPORT_ASSETS_CPP})
# The run report reads the plan snapshot (runs.plan_toml) for the verdict limits.
target_link_libraries(ats_reports PRIVATE tomlplusplus::tomlplusplus)

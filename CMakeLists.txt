cmake_minimum_required(VERSION 3.25)
project(ATS VERSION 0.1.0 LANGUAGES C CXX)

# ATS — production test station for pendulous quartz accelerometers.
# One library per folder (ats_db, ats_thermal, ats_fit, ats_reports, ats_station),
# one executable `ats`; every executable lands in build/bin/.

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(MODBUS REQUIRED IMPORTED_TARGET libmodbus)
# libpq (Debian libpq-dev) for the factory's central PostgreSQL store (db/central).
pkg_check_modules(PQ REQUIRED IMPORTED_TARGET libpq)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)

enable_testing()
include(GoogleTest)
include(cmake/ats_helpers.cmake)

# Version string compiled into every run and fit record.
set(ATS_SOFTWARE_VERSION "${PROJECT_VERSION}")
execute_process(COMMAND git describe --always --dirty
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE ATS_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(ATS_GIT_DESCRIBE)
  set(ATS_SOFTWARE_VERSION "${PROJECT_VERSION}+${ATS_GIT_DESCRIBE}")
endif()
set(ATS_SOURCE_DIR ${CMAKE_SOURCE_DIR})
# One generated file carries the version (configure_file rewrites it only when
# the text changes), so a commit does not recompile every source.
configure_file(cmake/version/ats_version.c.in ${CMAKE_BINARY_DIR}/generated/ats_version.c @ONLY)
add_library(ats_version STATIC ${CMAKE_BINARY_DIR}/generated/ats_version.c)
target_include_directories(ats_version PUBLIC ${CMAKE_SOURCE_DIR}/cmake/version)

# Order follows the layering: db, thermal, fit know nothing of each other;
# reports uses db + fit; station uses all of them.
add_subdirectory(tests/support)  # shared by every test binary (ats_test_support)
add_subdirectory(input)  # below every library: input files and text checks
add_subdirectory(db)
add_subdirectory(thermal)
add_subdirectory(fit)
add_subdirectory(reports)
add_subdirectory(station)
add_subdirectory(tests)

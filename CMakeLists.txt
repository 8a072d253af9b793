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

# Sanitizer builds (docs/fuzzing.md):
#   ATS_SANITIZE=ON (by hand, any compiler): everything with AddressSanitizer +
#     UndefinedBehaviorSanitizer, any undefined behaviour aborts the test.
#   ATS_FUZZ=ON (scripts/test --sanitize and scripts/fuzz, clang-15, build-asan/: see
#     scripts/lib/sanitize.sh): the same sanitizers plus libFuzzer's
#     coverage instrumentation; the target `fuzz` builds tests/fuzz/fuzz_<name>.
option(ATS_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(ATS_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
if(ATS_SANITIZE OR ATS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  # Eigen assumes nothing of malloc's alignment under ASan (__SANITIZE_ADDRESS__) and then
  # frees through its own aligned-malloc header, while Debian's libceres (no ASan) allocates
  # with plain malloc: Eigen objects made in libceres and destroyed in our code (Ceres'
  # GradientChecker results) read 8 bytes before the block. glibc's and ASan's malloc both
  # return 16-byte-aligned blocks on x86-64, which is what Eigen needs: say so.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(ATS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ATS_FUZZ needs clang (libFuzzer): configure with CC=clang-15 CXX=clang++-15 (scripts/fuzz does)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  # libstdc++ 12 declares std::expected only when __cpp_concepts >= 202002L; clang 15
  # implements the concepts <expected> uses but still reports 201907L.
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-D__cpp_concepts=202002L> -Wno-macro-redefined)
endif()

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

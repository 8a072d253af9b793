# ats_test_build_speed(target): test executables build faster — test bodies at
# -O1 (the code under test is in the -O3 libraries), GoogleTest precompiled, and
# test files compiled in batches of 6 (unity build: the headers are parsed once
# per batch). A test file whose file-local names clash with another's in a batch
# is listed in ATS_TESTS_OUTSIDE_UNITY below (none today: give file-local helpers
# a namespace named after the test file).
set(ATS_TESTS_OUTSIDE_UNITY)
function(ats_test_build_speed target)
  target_compile_options(${target} PRIVATE -O1)
  target_precompile_headers(${target} PRIVATE <gtest/gtest.h> <gmock/gmock.h> <string> <vector>)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 6)
  foreach(f ${ATS_TESTS_OUTSIDE_UNITY})
    set_source_files_properties(${ATS_SOURCE_DIR}/${f} TARGET_DIRECTORY ${target}
                                PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endforeach()
endfunction()

# Libraries compile their sources in batches of 8 too
# (unity build): each batch parses the standard, Eigen/Ceres, JSON and TOML headers
# once instead of once per file, which halves their compile time (CI budget,
# docs/fuzzing.md "In CI"). So file-local names (anonymous namespaces, statics)
# must be unique within a library: name them after what they are, or put them in
# a namespace named after the file. -DATS_UNITY_BUILD=OFF compiles file by file
# (e.g. to check that every file includes what it uses). The `ats` executable
# stays file by file: every cmd_*.cpp is its own command with its own local names.
option(ATS_UNITY_BUILD "Compile library sources in batches of 8 (unity build)" ON)
function(ats_source_batches target)
  if(ATS_UNITY_BUILD)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  endif()
endfunction()

# ats_library(NAME folder DEPS ...): one static library per folder.
#   sources: <folder>/src/*.cpp (and *.c), public headers: <folder>/include/ats/<folder>/
#   tests:   <folder>/tests/*_test.cpp -> one GoogleTest executable ats_<folder>_tests
#   benches: <folder>/bench/*_bench.cpp -> one Google Benchmark executable per file
function(ats_library folder)
  cmake_parse_arguments(ARG "" "" "DEPS;TEST_DEPS" ${ARGN})
  set(lib ats_${folder})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)
  if(srcs)
    add_library(${lib} STATIC ${srcs})
    target_include_directories(${lib} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${lib} PUBLIC ${ARG_DEPS} ats_version)
    target_compile_definitions(${lib} PRIVATE ATS_SOURCE_DIR="${ATS_SOURCE_DIR}")
    ats_source_batches(${lib})
  else()  # headers only so far
    add_library(${lib} INTERFACE)
    target_include_directories(${lib} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${lib} INTERFACE ${ARG_DEPS} ats_version)
  endif()

  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  if(tests)
    add_executable(${lib}_tests ${tests})
    target_link_libraries(${lib}_tests PRIVATE ${lib} ${ARG_TEST_DEPS} ats_test_support GTest::gtest_main GTest::gmock)
    ats_test_build_speed(${lib}_tests)
    target_compile_definitions(${lib}_tests PRIVATE
      ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
      ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    gtest_discover_tests(${lib}_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${folder} TIMEOUT 300)
  endif()

  file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(b ${benches})
    get_filename_component(name ${b} NAME_WE)
    # Benchmarks are built by the `bench` target (scripts/bench), not by `all`:
    # the test suite does not need them and they are a tenth of the build.
    add_executable(${name} EXCLUDE_FROM_ALL ${b})
    target_link_libraries(${name} PRIVATE ${lib} ${ARG_TEST_DEPS} ats_test_support benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE
      ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
      ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    add_dependencies(bench ${name})
    list(APPEND ATS_BENCHES ${name})
  endforeach()
endfunction()

add_custom_target(bench)

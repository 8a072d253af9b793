# tests/fuzz — libFuzzer targets of the parsers (docs/fuzzing.md).
#
# Normal build: ats_fuzz_regression_tests runs every seed and every reproducer in
# findings/ through the targets' property checks (part of ctest).
# Sanitizer build (scripts/test --sanitize and scripts/fuzz: clang-15, -DATS_FUZZ=ON,
# build-asan/): also one libFuzzer executable fuzz_<name> per target, built by `fuzz`.
set(ATS_FUZZ_NAMES csv plan register_map scpi modbus_reply blob blob_c)
set(ATS_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# The blob decoders are three files of ats_reports; the fuzz build compiles them
# alone rather than all of ats_reports (HTML reports, and through ats_fit, Ceres).
set(ATS_FUZZ_BLOB_SOURCES ${ATS_SOURCE_DIR}/reports/src/coeff_blob.cpp
    ${ATS_SOURCE_DIR}/reports/src/coefficient_set.cpp ${ATS_SOURCE_DIR}/reports/src/coeff_json.cpp)

# Built in both trees: in the sanitizer tree (ATS_FUZZ) every seed and finding also runs
# under ASan + UBSan in `scripts/test --sanitize`.
set(sources fuzz_regression_test.cpp harness.cpp)
foreach(n ${ATS_FUZZ_NAMES})
  list(APPEND sources fuzz_${n}.cpp)
endforeach()
add_executable(ats_fuzz_regression_tests ${sources})
target_link_libraries(ats_fuzz_regression_tests PRIVATE ats_db ats_station_plan ats_station_instruments
                      ats_thermal ats_reports ats_coeff_c ats_input ats_test_support GTest::gtest_main)
target_compile_definitions(ats_fuzz_regression_tests PRIVATE ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
                           ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
gtest_discover_tests(ats_fuzz_regression_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS fuzz TIMEOUT 300)
if(NOT ATS_FUZZ)
  return()
endif()

add_custom_target(fuzz)
foreach(n ${ATS_FUZZ_NAMES})
  set(exe fuzz_${n})
  add_executable(${exe} harness.cpp fuzz_${n}.cpp)
  target_compile_definitions(${exe} PRIVATE ATS_LIBFUZZER_TARGET=1 ATS_SOURCE_DIR="${ATS_SOURCE_DIR}")
  target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${exe} PRIVATE ats_input)
  add_dependencies(fuzz ${exe})
endforeach()
target_link_libraries(fuzz_csv PRIVATE ats_db)
target_link_libraries(fuzz_plan PRIVATE ats_station_plan ats_station_instruments)
target_link_libraries(fuzz_register_map PRIVATE ats_thermal)
target_link_libraries(fuzz_scpi PRIVATE ats_station_instruments)
target_link_libraries(fuzz_modbus_reply PRIVATE ats_thermal)
foreach(exe fuzz_blob fuzz_blob_c)
  target_sources(${exe} PRIVATE ${ATS_FUZZ_BLOB_SOURCES})
  target_include_directories(${exe} PRIVATE ${ATS_SOURCE_DIR}/reports/include)
  target_link_libraries(${exe} PRIVATE nlohmann_json::nlohmann_json)
endforeach()
target_link_libraries(fuzz_blob_c PRIVATE ats_coeff_c)

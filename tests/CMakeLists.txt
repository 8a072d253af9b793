# Cross-folder and end-to-end tests. GoogleTest files: tests/*_test.cpp.
# Python tests: tests/python/test_*.py, run under Debian's /usr/bin/python3.
file(GLOB e2e_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(e2e_tests)
  add_executable(ats_e2e_tests ${e2e_tests})
  target_link_libraries(ats_e2e_tests PRIVATE ats_station_jobs ats_station_run ats_station_rig ats_reports ats_coeff_c
                      ats_test_support GTest::gtest_main GTest::gmock)
  target_compile_definitions(ats_e2e_tests PRIVATE
    ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
    ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
  add_dependencies(ats_e2e_tests ats)
  ats_test_build_speed(ats_e2e_tests)
  gtest_discover_tests(ats_e2e_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS e2e TIMEOUT 300)
endif()

file(GLOB py_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
# These run `ats demo` on the demo plan as shipped, whose rig links are the fixed
# /tmp/ats-rig/{scanner,positioner} (fixtures/plans/demo.toml): two at once would meet
# at the serial ports' device lock ("in use by pid"), so ctest -j runs them one at a time.
set(demo_link_tests test_demo_trend test_fit_cli test_report_chromium test_serve_demo_line)
foreach(t ${py_tests})
  get_filename_component(name ${t} NAME_WE)
  add_test(NAME py.${name} COMMAND /usr/bin/python3 -m unittest -v ${name}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(py.${name} PROPERTIES LABELS python TIMEOUT 300
    ENVIRONMENT "ATS_BIN_DIR=${CMAKE_RUNTIME_OUTPUT_DIRECTORY};ATS_SOURCE_DIR=${ATS_SOURCE_DIR}")
  if(name IN_LIST demo_link_tests)
    set_tests_properties(py.${name} PROPERTIES RESOURCE_LOCK ats_demo_rig_links)
  endif()
endforeach()

# libFuzzer targets and the regression test of their findings (tests/fuzz/).
add_subdirectory(fuzz)

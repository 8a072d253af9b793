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
  else()  # headers only so far
    add_library(${lib} INTERFACE)
    target_include_directories(${lib} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${lib} INTERFACE ${ARG_DEPS} ats_version)
  endif()

  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*_test.cpp)
  if(tests)
    add_executable(${lib}_tests ${tests})
    target_link_libraries(${lib}_tests PRIVATE ${lib} ${ARG_TEST_DEPS} GTest::gtest_main GTest::gmock)
    target_compile_definitions(${lib}_tests PRIVATE
      ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
      ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    gtest_discover_tests(${lib}_tests DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS ${folder} TIMEOUT 300)
  endif()

  file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(b ${benches})
    get_filename_component(name ${b} NAME_WE)
    add_executable(${name} ${b})
    target_link_libraries(${name} PRIVATE ${lib} ${ARG_TEST_DEPS} benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE
      ATS_SOURCE_DIR="${ATS_SOURCE_DIR}"
      ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
    add_dependencies(bench ${name})
    list(APPEND ATS_BENCHES ${name})
  endforeach()
endfunction()

add_custom_target(bench)

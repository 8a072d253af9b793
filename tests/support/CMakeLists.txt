# ats_test_support — what every test binary shares: temporary folders, files and
# paths, child processes (build/bin/ats) with a time limit, the JSON lines of
# `ats run --json`, the virtual rig started for a plan (in this process or as an
# `ats rig` child), what a store holds about a run, a throw-away PostgreSQL
# server (pg_cluster.hpp), the pymodbus F4T-like chamber peer (foreign_peer.hpp),
# the pyserial ESPEC-like chamber peer (espec_peer.hpp), the engine tests' two-device plan text
# (plan_toml.hpp).
# Used by tests only (it is not a product library: see docs/architecture.md).
add_library(ats_test_support STATIC src/temp_dir.cpp src/files.cpp src/child.cpp src/json_lines.cpp src/rig.cpp
            src/run_store.cpp src/pg_cluster.cpp src/foreign_peer.cpp src/espec_peer.cpp src/plan_toml.cpp)
target_include_directories(ats_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ats_test_support PUBLIC nlohmann_json::nlohmann_json ats_station_rig ats_db GTest::gtest
                      PRIVATE PkgConfig::PQ)
target_compile_definitions(ats_test_support PRIVATE
  ATS_SOURCE_DIR="${ATS_SOURCE_DIR}" ATS_BIN_DIR="${CMAKE_RUNTIME_OUTPUT_DIRECTORY}")
ats_source_batches(ats_test_support)

# ats_station_run — the run engine: states, clocks, deadlines, sampler,
# recorder, resume, progress, verdicts, thermal training.
ats_library(station_run DEPS ats_station_plan ats_station_instruments ats_thermal ats_db ats_fit ats_input
            nlohmann_json::nlohmann_json Threads::Threads
            TEST_DEPS ats_station_sim ats_station_rig)

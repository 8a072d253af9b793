# ats_station_jobs — work on stored or planned runs: the fit job (fits stored per device,
# their firmware residual through the coefficient export and the C99 reference of
# ats_reports, lineage, acceptance) and plan check (predicted σ from a simulated timeline).
ats_library(station_jobs DEPS ats_station_run ats_station_plan ats_station_sim ats_thermal ats_db ats_fit
            ats_reports ats_input nlohmann_json::nlohmann_json)

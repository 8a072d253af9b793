# ats_station_rig — the virtual rig: pseudo-terminals, the scanner and
# positioner servers, the accelerometer bank, rig assembly with the chamber
# simulator. Nothing but the CLI and tests depends on it.
ats_library(station_rig DEPS ats_station_plan ats_station_instruments ats_station_sim ats_thermal Threads::Threads
            nlohmann_json::nlohmann_json)

# ats_station_plan — plan model, TOML reader, validation, profile and chamber
# settings from a plan, plan JSON.
ats_library(station_plan DEPS ats_thermal ats_station_instruments ats_input tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

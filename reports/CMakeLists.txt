ats_library(reports DEPS ats_db ats_fit nlohmann_json::nlohmann_json)

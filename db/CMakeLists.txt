ats_library(db DEPS SQLite::SQLite3 Threads::Threads nlohmann_json::nlohmann_json)

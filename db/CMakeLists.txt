ats_library(db DEPS ats_input SQLite::SQLite3 Threads::Threads nlohmann_json::nlohmann_json)
# The factory's central PostgreSQL store (ats_db_central) builds on this one.
add_subdirectory(central)

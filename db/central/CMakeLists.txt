# ats_db_central — the factory's central PostgreSQL store: its schema and migrations,
# the sync from a station's SQLite store, and the queries `ats trend`, `ats report
# --device` and `ats export` make against it (docs/central-store.md). Plain libpq.
ats_library(db_central DEPS ats_db PkgConfig::PQ nlohmann_json::nlohmann_json)

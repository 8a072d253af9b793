// admin.hpp — what the central store's owner does: give logins their role, and look at
// what the store holds (`ats central grant`, `ats central info`).
//
// Roles (docs/central-store.md "Roles"): a station login inserts rows of its own station
// only (row-level security on runs, a per-statement check on every row of a run); an
// engineer login reads everything and writes nothing; an exporter login reads and
// records exports (`ats export --db postgresql://…`). Passwords are never handled here:
// the owner sets them with psql's \password, stations keep them in ~/.pgpass.
#pragma once

#include "ats/db/central/connection.hpp"

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ats::db::central {

enum class LoginRole { station, engineer, exporter };

/// Make `login` (created as a login role without a password when missing) a member of
/// ats_station / ats_engineer / ats_exporter. For a station: the station row is added
/// when missing and the login writes for it from then on (a login writes for one
/// station). Fails with invalid_argument (empty login or station), auth (the connected
/// role may not create roles or grant them), or the server's error.
[[nodiscard]] Status grant_login(Connection& c, std::string_view login, LoginRole role, std::string_view station = {});

struct CentralSummary {
  int schema_version = 0;
  std::vector<std::pair<std::string, long long>> counts;             ///< table → rows
  std::vector<std::pair<std::string, long long>> sample_partitions;  ///< samples_YYYY_MM → rows
  std::vector<std::pair<std::string, std::string>> station_logins;   ///< login → station
};

/// Schema version, row counts, sample partitions and station logins.
[[nodiscard]] Result<CentralSummary> summarize(Connection& c);

}  // namespace ats::db::central

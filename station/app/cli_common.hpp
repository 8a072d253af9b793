// cli_common.hpp — what every `ats` subcommand does the same way: open the store, map a
// store error to the exit code, check a date, an output folder and a row id.
//
// Exit codes (docs/cli.md): 0 ok; 1 bad input (an unknown run / device / lot / station /
// parameter, a named file that does not exist, a failed check); 2 usage; 3 runtime failure
// — for the store: it exists but cannot be opened, read or written (corrupt, not a
// database, a schema this ATS cannot read, locked, I/O). Messages are one line on stderr,
// "ats <command>: …".
#pragma once

#include "ats/db/database.hpp"

#include <CLI/CLI.hpp>

#include <expected>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace ats::app {

/// --db FILE, else $ATS_DB, else out/ats.db.
std::filesystem::path database_path(const std::string& db_option);

/// Open an existing store. A missing file prints "<path>: no such database file (give --db
/// FILE or set ATS_DB)" and gives 1; any other failure prints the store's message and gives
/// 3. `command` is the prefix of the message ("report", "db info").
std::expected<db::Database, int> open_existing_store(std::string_view command, const std::filesystem::path& path,
                                                     bool read_only);

/// Exit code of a store error met while running a command: not_found and
/// invalid_argument are the user's input (1), everything else a store failure (3).
int exit_code_for(const db::Error& e);

/// Who does it: `given` (--by, --operator) when not empty, else the login name — the
/// name the session was logged in as (getlogin), else the account of the process
/// (getpwuid(geteuid())), else "unknown". $USER is not read: anyone can set it.
std::string person_or_login(const std::string& given);

/// Print "ats <command>: <message>" on stderr and return `code`.
int fail(std::string_view command, int code, std::string_view message);

/// A UTC date or date-time as `--since` takes it: YYYY-MM-DD, optionally followed by
/// THH:MM, THH:MM:SS or THH:MM:SS.fff and an optional Z, with a real calendar date and
/// time. nullopt when valid, else what is wrong ("'yesterday': expected YYYY-MM-DD …").
std::optional<std::string> check_utc_date(std::string_view text);

/// An output file's folder must exist (ATS does not create folders the user named):
/// nullopt when it does, else "<folder>: no such folder (create it first)". A bare file
/// name (current folder) is fine.
std::optional<std::string> check_output_folder(const std::filesystem::path& file);

/// CLI11 check for a row id (runs.id, fits.id): a positive integer, one-line message
/// ("expected a run id, a positive integer such as 12, got 'abc'").
CLI::Validator row_id(std::string what);

}  // namespace ats::app

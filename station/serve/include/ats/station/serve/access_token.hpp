// access_token.hpp — the secret that turns the read-only station page into one that
// may act (start, pause, resume, abort).
//
// `ats serve` keeps one token per database in <state dir>/token (state_dir_for(db):
// the folder <db stem>-serve beside the database, mode 0700), readable by its owner
// only (mode 0600). It is made on the first start (128 random bits from
// /dev/urandom as 32 lowercase hex digits) and reused afterwards, so a browser that
// has it keeps working across restarts. It is printed at start-up; the browser sends
// it in the request header X-ATS-Token (never in a cookie, so another site cannot
// make the browser act for it: a cross-site request cannot set that header without a
// CORS preflight, which the server never grants).
#pragma once

#include "ats/thermal/error.hpp"

#include <filesystem>
#include <string>
#include <string_view>

namespace ats::station::serve {

/// <dir of db>/<stem of db>-serve, e.g. out/ats.db → out/ats-serve.
std::filesystem::path state_dir_for(const std::filesystem::path& db_path);

/// Create `dir` (and parents) if missing, with mode 0700 for the last component.
/// Fails (fatal) naming the folder and the OS error.
[[nodiscard]] thermal::Status ensure_private_dir(const std::filesystem::path& dir);

/// The token in `file`, created (0600, atomically: temporary file + rename) when
/// missing. Fails (fatal, naming the file) when it cannot be read or written, when it
/// does not hold exactly 32 hex digits (and a newline), or when its mode lets anyone
/// but the owner read or write it ("chmod 600 FILE").
[[nodiscard]] thermal::Result<std::string> load_or_create_token(const std::filesystem::path& file);

/// True when `given` equals `token` (comparison time does not depend on where they
/// differ). An empty token never matches.
bool token_matches(std::string_view token, std::string_view given);

}  // namespace ats::station::serve

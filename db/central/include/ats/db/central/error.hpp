// error.hpp — expected failures of the central store as values.
//
// Every fallible function in ats::db::central returns Status (std::expected<void, Error>)
// or Result<T> (std::expected<T, Error>). Exceptions remain for programmer errors.
// The kinds say what a caller can do: `connection` is the one retryable kind (the server
// was unreachable or the link broke: run the same command again when it is back; a sync
// leaves nothing half-written), the others need a person.
#pragma once

#include "ats/db/error.hpp"

#include <expected>
#include <string>

namespace ats::db::central {

enum class ErrorCode {
  connection,        ///< server unreachable, or the connection broke mid-way (retryable)
  auth,              ///< login refused, password missing, or the role may not do this
  schema,            ///< the central schema is missing, older or newer than this build
  conflict,          ///< the station and the central store disagree; refused, nothing overwritten
  invalid_argument,  ///< a bad URL / option (e.g. a password written into the URL)
  not_found,         ///< the device, fit, station … asked for is not in the central store
  local_store,       ///< the station's SQLite store failed (message carries its error)
  internal,          ///< any other server failure (message carries SQLSTATE and the server's text)
};

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;   ///< one line naming the server / table / run involved
  std::string sqlstate;  ///< the server's SQLSTATE when it sent one, e.g. "42501"
};

template <class T>
using Result = std::expected<T, Error>;
using Status = std::expected<void, Error>;

/// True for the kinds worth retrying unchanged (ErrorCode::connection).
inline bool retryable(const Error& e) { return e.code == ErrorCode::connection; }

/// The name of a kind, e.g. "connection", for messages and --json output.
const char* to_string(ErrorCode code);

/// An ats::db::Error for callers that speak the station store's errors (the store
/// reader interface): not_found / invalid_argument / conflict→constraint keep their
/// meaning, everything else becomes io (connection, auth) or internal.
db::Error to_db_error(const Error& e);

/// A station-store error carried through the central library (ErrorCode::local_store,
/// or not_found / invalid_argument when that is what the store said).
Error from_db_error(const db::Error& e);

}  // namespace ats::db::central

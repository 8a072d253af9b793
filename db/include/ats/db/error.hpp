// error.hpp — expected failures of the store as values.
//
// Every fallible function in ats::db returns Status (std::expected<void, Error>: ok, or
// why not) or Result<T> (std::expected<T, Error>: a value, or why not). Exceptions remain
// for programmer errors (value() on an error throws std::bad_expected_access).
// ats::db deliberately does not depend on ats::thermal, so it has its own Error with the
// same shape as ats/thermal/error.hpp.
#pragma once

#include <expected>
#include <string>

namespace ats::db {

/// What went wrong, coarse enough for a caller to decide what to do.
enum class ErrorCode {
  io,              ///< cannot create / open / write the file (permissions, disk full, not a database)
  schema_too_new,  ///< file written by a newer ATS: its user_version is above kSchemaVersion
  constraint,      ///< a UNIQUE / CHECK / NOT NULL / foreign-key rule refused the data
  not_found,       ///< the run, device, fit … asked for does not exist
  invalid_argument,///< the caller passed a value outside what the schema accepts
  busy,            ///< another connection held the write lock longer than the busy timeout
  held,            ///< a run is leased by another live process (the message names pid and host)
  internal,        ///< any other SQLite failure (message carries SQLite's text)
};

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;  ///< one line naming the file and the table / field involved
};

/// A value, or an Error saying why not.
template <class T>
using Result = std::expected<T, Error>;

/// Ok, or an Error saying why not.
using Status = std::expected<void, Error>;

}  // namespace ats::db

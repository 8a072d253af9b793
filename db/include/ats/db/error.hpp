// error.hpp — expected failures of the store as values.
//
// Every fallible function in ats::db returns Status (no value) or Result<T>.
// Exceptions are reserved for programmer errors (calling value() on an error).
// ats::db deliberately does not depend on ats::thermal, so it has its own small
// type with the same shape as ats/thermal/outcome.hpp.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ats::db {

/// What went wrong, coarse enough for a caller to decide what to do.
enum class ErrorCode {
  io,              ///< cannot create / open / write the file (permissions, disk full, not a database)
  schema_too_new,  ///< file written by a newer ATS: its user_version is above kSchemaVersion
  constraint,      ///< a UNIQUE / CHECK / NOT NULL / foreign-key rule refused the data
  not_found,       ///< the run, device, fit … asked for does not exist
  invalid_argument,///< the caller passed a value outside what the schema accepts
  busy,            ///< another connection held the write lock longer than the busy timeout
  internal,        ///< any other SQLite failure (message carries SQLite's text)
};

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;  ///< one line naming the file and the table / field involved
};

/// Status: ok, or an Error saying why not.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error e) : error_(std::move(e)) {}  // NOLINT: implicit from Error is the point
  static Status ok() { return {}; }
  bool is_ok() const { return !error_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const Error& error() const {
    if (!error_) throw std::logic_error("Status::error() on ok");
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

/// Result<T>: a value, or an Error. value() on an error is a programmer error (throws).
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T v) : value_(std::move(v)) {}      // NOLINT
  Result(Error e) : error_(std::move(e)) {}  // NOLINT
  bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const T& value() const& {
    if (!value_) throw std::logic_error("Result::value() on error: " + error_->message);
    return *value_;
  }
  T& value() & {
    if (!value_) throw std::logic_error("Result::value() on error: " + error_->message);
    return *value_;
  }
  T&& value() && {
    if (!value_) throw std::logic_error("Result::value() on error: " + error_->message);
    return std::move(*value_);
  }
  const Error& error() const {
    if (!error_) throw std::logic_error("Result::error() on a value");
    return *error_;
  }
  Status status() const { return value_ ? Status::ok() : Status(*error_); }

 private:
  std::optional<T> value_;
  std::optional<Error> error_;
};

}  // namespace ats::db

// error.hpp — expected failures as values (DESIGN.md: ok / retryable / fatal).
//
// Drivers return Status (std::expected<void, Error>: ok, or why not) or Result<T>
// (std::expected<T, Error>: a value, or why not). `retryable` means the same call may
// succeed if repeated (timeout, CRC error, dropped reply); `fatal` means it will not
// (illegal address, unsupported feature, configuration error). Exceptions remain for
// programmer errors (value() on an error throws std::bad_expected_access).
#pragma once

#include <expected>
#include <string>
#include <utility>

namespace ats::thermal {

enum class OutcomeKind { ok, retryable, fatal };

struct Error {
  OutcomeKind kind = OutcomeKind::fatal;
  std::string message;  ///< one line, names endpoint / register / unit id where relevant
};

/// A value, or an Error saying why not.
template <class T>
using Result = std::expected<T, Error>;

/// Ok, or an Error saying why not.
using Status = std::expected<void, Error>;

/// `return fatal("...");` from a function returning Status or Result<T>.
inline std::unexpected<Error> fatal(std::string message) {
  return std::unexpected(Error{OutcomeKind::fatal, std::move(message)});
}

/// `return retryable("...");` from a function returning Status or Result<T>.
inline std::unexpected<Error> retryable(std::string message) {
  return std::unexpected(Error{OutcomeKind::retryable, std::move(message)});
}

/// OutcomeKind::ok when `r` holds a value (or is an ok Status), else the error's kind.
template <class T>
OutcomeKind kind_of(const std::expected<T, Error>& r) {
  return r ? OutcomeKind::ok : r.error().kind;
}

/// The outcome of `r` without its value: ok, or a copy of the error.
template <class T>
Status status_of(const Result<T>& r) {
  if (r) return {};
  return std::unexpected(r.error());
}

}  // namespace ats::thermal

// outcome.hpp — expected failures as values (DESIGN.md: ok / retryable / fatal).
//
// Drivers return Status (no value) or Result<T>. Exceptions are reserved for
// programmer errors. `retryable` means the same call may succeed if repeated
// (timeout, CRC error, dropped reply); `fatal` means it will not (illegal
// address, unsupported feature, configuration error).
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ats::thermal {

enum class OutcomeKind { ok, retryable, fatal };

struct Error {
  OutcomeKind kind = OutcomeKind::fatal;
  std::string message;  ///< one line, names endpoint / register / unit id where relevant
};

/// Status: ok, or an Error saying why not.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error e) : error_(std::move(e)) {}  // NOLINT: implicit from Error is the point
  static Status ok() { return {}; }
  bool is_ok() const { return !error_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  OutcomeKind kind() const { return error_ ? error_->kind : OutcomeKind::ok; }
  const Error& error() const { return *error_; }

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
  OutcomeKind kind() const { return value_ ? OutcomeKind::ok : error_->kind; }
  const T& value() const {
    if (!value_) throw std::logic_error("Result::value() on error: " + error_->message);
    return *value_;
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

}  // namespace ats::thermal

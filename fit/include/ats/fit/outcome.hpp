// outcome.hpp — expected failures of the fit library as values.
//
// fit knows nothing of thermal/db, so it carries its own small Result type with
// the same shape as ats::thermal::Result (value or one-line error message).
// Calling value() on an error is a programmer error and throws std::logic_error.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>

namespace ats::fit {

struct FitError {
  std::string message;  ///< one line: which field / device / run and what was expected
};

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T v) : value_(std::move(v)) {}         // NOLINT: implicit on purpose
  Result(FitError e) : error_(std::move(e)) {}  // NOLINT
  bool is_ok() const { return value_.has_value(); }
  explicit operator bool() const { return is_ok(); }
  const T& value() const {
    if (!value_) throw std::logic_error("fit::Result::value() on error: " + error_->message);
    return *value_;
  }
  T& value() {
    if (!value_) throw std::logic_error("fit::Result::value() on error: " + error_->message);
    return *value_;
  }
  const FitError& error() const {
    if (!error_) throw std::logic_error("fit::Result::error() on a value");
    return *error_;
  }

 private:
  std::optional<T> value_;
  std::optional<FitError> error_;
};

}  // namespace ats::fit

// error.hpp — expected failures of the fit library as values.
//
// Fallible fit functions return Result<T> (std::expected<T, FitError>: a value, or a
// one-line message saying why not). fit knows nothing of thermal/db, so it has its own
// error type. Exceptions remain for programmer errors (value() on an error throws
// std::bad_expected_access).
#pragma once

#include <expected>
#include <string>

namespace ats::fit {

struct FitError {
  std::string message;  ///< one line: which field / device / run and what was expected
};

/// A value, or a FitError saying why not.
template <class T>
using Result = std::expected<T, FitError>;

}  // namespace ats::fit

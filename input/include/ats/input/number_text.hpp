// number_text.hpp — one number written for a message, the way printf writes it.
#pragma once

#include <string>

namespace ats::input {

/// `v` written by printf's `format`, which holds exactly one double conversion and
/// optional text around it ("%.4g", "%+.6g °C", "%.1f s"). The result is cut at 127
/// bytes (snprintf's truncation); a message's numbers are far shorter. Never throws
/// beyond std::string's allocation.
std::string number_text(const char* format, double v);

}  // namespace ats::input

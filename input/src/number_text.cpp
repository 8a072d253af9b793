#include "ats/input/number_text.hpp"

#include <cstdio>

namespace ats::input {

std::string number_text(const char* format, double v) {
  char buf[128];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

}  // namespace ats::input

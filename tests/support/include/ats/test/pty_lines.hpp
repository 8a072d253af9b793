// pty_lines.hpp — reading what a driver sent from the master side of a pseudo-terminal.
#pragma once

#include <string>

#include <unistd.h>

namespace ats::test {

/// Bytes read from `master_fd` up to and including the first '\n', waiting at
/// most about 2 s (2000 polls of 1 ms); what arrived so far when none came.
inline std::string read_master_line(int master_fd) {
  std::string got;
  for (int i = 0; i < 2000 && (got.empty() || got.back() != '\n'); ++i) {
    char c;
    if (::read(master_fd, &c, 1) == 1) got += c;
    else ::usleep(1000);
  }
  return got;
}

}  // namespace ats::test

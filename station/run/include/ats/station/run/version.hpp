// version.hpp — the software version stored with every run, fit and export.
#pragma once

#include <string>

namespace ats::station {

/// Version string "MAJOR.MINOR.PATCH+<git describe>" fixed at configure time.
std::string software_version();

}  // namespace ats::station

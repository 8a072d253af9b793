#include "ats/version.h"
#include "ats/station/run/version.hpp"

namespace ats::station {

std::string software_version() { return ats_software_version(); }

}  // namespace ats::station

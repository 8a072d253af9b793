#include "ats/station/version.hpp"

namespace ats::station {

std::string software_version() { return ATS_SOFTWARE_VERSION; }

}  // namespace ats::station

ats_library(thermal DEPS ats_input PkgConfig::MODBUS tomlplusplus::tomlplusplus Threads::Threads)

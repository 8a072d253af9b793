ats_library(thermal DEPS PkgConfig::MODBUS tomlplusplus::tomlplusplus Threads::Threads)

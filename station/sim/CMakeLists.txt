# ats_station_sim — device models without I/O: the simulated accelerometer, its
# configuration, the thermal-cycle counter. Shared by the rig and plan check.
ats_library(station_sim DEPS ats_thermal ats_input tomlplusplus::tomlplusplus)

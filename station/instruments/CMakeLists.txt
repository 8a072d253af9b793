# ats_station_instruments — hardware drivers only: serial port (termios), SCPI
# lines, the DMM/scanner and the positioner. Tests talk to the rig's simulators.
ats_library(station_instruments DEPS ats_thermal ats_input Threads::Threads
            TEST_DEPS ats_station_rig)

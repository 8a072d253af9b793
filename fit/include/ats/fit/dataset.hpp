// dataset.hpp — what the fit consumes: plain samples of one device (no db types).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace ats::fit {

/// One reading of one device.
struct FitSample {
  double time_s = 0.0;         ///< time since any fixed origin, s (monotonic within a run)
  double output = 0.0;         ///< raw output in the dataset's output unit (e.g. mA)
  double input_g = 0.0;        ///< a_i, input-axis acceleration, g
  double pendulous_g = 0.0;    ///< a_p, pendulous-axis acceleration, g
  double output_axis_g = 0.0;  ///< a_o, output-axis acceleration, g
  std::optional<double> device_temp_c;  ///< instrument's own temperature sensor, °C, when read
  double case_temp_c = 0.0;             ///< case / fixture temperature, °C
  int run_index = 0;                    ///< which run (thermal cycle) the sample belongs to
};

/// All samples of one device (any number of runs, any order; the fit sorts by run, time).
struct FitDataset {
  std::string device_serial;
  std::string output_unit = "mA";  ///< unit of FitSample::output; K1 is in output_unit per g
  std::vector<FitSample> samples;
};

}  // namespace ats::fit

ats_library(fit DEPS Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)
# Ceres + Eigen are most of each fit source's compile time: parse them once.
target_precompile_headers(ats_fit PRIVATE <ceres/ceres.h> <Eigen/Dense>)

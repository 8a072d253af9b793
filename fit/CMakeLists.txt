ats_library(fit DEPS Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json)

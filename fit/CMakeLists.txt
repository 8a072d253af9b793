ats_library(fit DEPS Ceres::ceres Eigen3::Eigen)

// Fixed-size Eigen aliases shared by the rig model. Every templated function in lib/model
// is written on these so that the same code runs on double and on ceres::Jet without
// heap allocation (fixed-size Eigen objects live on the stack).
#pragma once

#include <Eigen/Core>

namespace fhc::model {

template <typename T>
using Vec2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Mat2 = Eigen::Matrix<T, 2, 2>;

using Vector2 = Vec2<double>;
using Matrix2 = Mat2<double>;

}  // namespace fhc::model

#include "core/se3.h"

#include <cmath>

namespace saki::core {
namespace {

constexpr double kSe3SmallAngle = 1e-4;

// The left Jacobian of SO(3), V(ω) = I + b [ω]× + c [ω]×², with
// b = (1 − cos θ)/θ², c = (θ − sin θ)/θ³.
Eigen::Matrix3d LeftJacobian(const Eigen::Vector3d& omega) {
  const double theta2 = omega.squaredNorm();
  const double theta = std::sqrt(theta2);
  double b, c;
  if (theta < kSe3SmallAngle) {
    b = 0.5 - theta2 / 24.0;
    c = 1.0 / 6.0 - theta2 / 120.0;
  } else {
    b = (1.0 - std::cos(theta)) / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d W = Hat(omega);
  return Eigen::Matrix3d::Identity() + b * W + c * W * W;
}

// V(ω)⁻¹ = I − ½ [ω]× + d [ω]×², d = (1 − θ sin θ / (2 (1 − cos θ))) / θ².
Eigen::Matrix3d LeftJacobianInverse(const Eigen::Vector3d& omega) {
  const double theta2 = omega.squaredNorm();
  const double theta = std::sqrt(theta2);
  double d;
  if (theta < kSe3SmallAngle) {
    d = 1.0 / 12.0 + theta2 / 720.0;
  } else {
    // 1 − cos θ = 2 sin²(θ/2) and sin θ = 2 sin(θ/2) cos(θ/2) keep this accurate near 0 and π.
    const double half = 0.5 * theta;
    d = (1.0 - half * std::cos(half) / std::sin(half)) / theta2;
  }
  const Eigen::Matrix3d W = Hat(omega);
  return Eigen::Matrix3d::Identity() - 0.5 * W + d * W * W;
}

}  // namespace

SE3 SE3::Exp(const Vector6d& xi) {
  const Eigen::Vector3d v = xi.head<3>();
  const Eigen::Vector3d omega = xi.tail<3>();
  return SE3(SO3::Exp(omega), LeftJacobian(omega) * v);
}

SE3::Vector6d SE3::Log() const {
  const Eigen::Vector3d omega = rotation_.Log();
  Vector6d xi;
  xi.head<3>() = LeftJacobianInverse(omega) * translation_;
  xi.tail<3>() = omega;
  return xi;
}

SE3 SE3::Interpolate(const SE3& a, const SE3& b, double t) {
  return SE3(SO3::Interpolate(a.rotation_, b.rotation_, t),
             (1.0 - t) * a.translation_ + t * b.translation_);
}

SE3 SE3::InterpolateScrew(const SE3& a, const SE3& b, double t) {
  return a * Exp(t * (a.Inverse() * b).Log());
}

Eigen::Matrix4d SE3::ToMatrix4() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation_.matrix();
  T.topRightCorner<3, 1>() = translation_;
  return T;
}

}  // namespace saki::core

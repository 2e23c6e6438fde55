#include "core/se2.h"

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace saki::core {
namespace {
constexpr double kSe2SmallAngle = 1e-4;
}  // namespace

double WrapAngle(double angle) {
  constexpr double kPi = std::numbers::pi;
  if (angle > -kPi && angle <= kPi) return angle;
  double wrapped = std::remainder(angle, 2.0 * kPi);  // in [−π, π]
  if (wrapped <= -kPi) wrapped += 2.0 * kPi;
  return wrapped;
}

Eigen::Matrix2d SE2::rotation() const {
  const double c = std::cos(angle_), s = std::sin(angle_);
  Eigen::Matrix2d R;
  R << c, -s, s, c;
  return R;
}

SE2 SE2::Inverse() const {
  const Eigen::Matrix2d R = rotation();
  return SE2(-(R.transpose() * translation_), -angle_);
}

SE2 SE2::operator*(const SE2& other) const {
  return SE2(rotation() * other.translation_ + translation_, angle_ + other.angle_);
}

Eigen::Vector2d SE2::operator*(const Eigen::Vector2d& p_B) const {
  return rotation() * p_B + translation_;
}

SE2 SE2::Exp(const Eigen::Vector3d& xi) {
  const double theta = xi.z();
  double a, b;  // V = [[a, −b], [b, a]]
  if (std::abs(theta) < kSe2SmallAngle) {
    a = 1.0 - theta * theta / 6.0;
    b = 0.5 * theta - theta * theta * theta / 24.0;
  } else {
    a = std::sin(theta) / theta;
    b = (1.0 - std::cos(theta)) / theta;
  }
  const Eigen::Vector2d t(a * xi.x() - b * xi.y(), b * xi.x() + a * xi.y());
  return SE2(t, theta);
}

Eigen::Vector3d SE2::Log() const {
  const double theta = angle_;
  const double half = 0.5 * theta;
  // V⁻¹ = [[α, β], [−β, α]] with α = (θ/2) cot(θ/2), β = θ/2.
  const double alpha = std::abs(theta) < kSe2SmallAngle ? 1.0 - theta * theta / 12.0
                                                        : half * std::cos(half) / std::sin(half);
  const double beta = half;
  return Eigen::Vector3d(alpha * translation_.x() + beta * translation_.y(),
                         -beta * translation_.x() + alpha * translation_.y(), theta);
}

SE2 SE2::Interpolate(const SE2& a, const SE2& b, double t) {
  const double dtheta = WrapAngle(b.angle_ - a.angle_);
  return SE2((1.0 - t) * a.translation_ + t * b.translation_, a.angle_ + t * dtheta);
}

SE3 SE2::ToSE3(double z) const {
  return SE3(SO3::RotZ(angle_), Eigen::Vector3d(translation_.x(), translation_.y(), z));
}

SE2 SE2::FromSE3(const SE3& X) {
  const Eigen::Matrix3d& R = X.rotation().matrix();
  const double cx = R(0, 0), sx = R(1, 0);
  SAKI_THROW_UNLESS(std::hypot(cx, sx) > 1e-9,
                    "SE2::FromSE3: the x axis is vertical, so the heading is undefined");
  return SE2(X.translation().x(), X.translation().y(), std::atan2(sx, cx));
}

}  // namespace saki::core

#include "core/se3.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/test/lie_test_util.h"

namespace saki::core {
namespace {

using test::RandomLie;
using test::TransformDistance;
using Vector6d = SE3::Vector6d;
constexpr int kSe3Trials = 10000;

Vector6d RandomTwist(RandomLie& rand) {
  Vector6d xi;
  xi.head<3>() = rand.Point(3.0);
  xi.tail<3>() = rand.RotationVector(std::numbers::pi - 1e-3);
  return xi;
}

TEST(SE3Test, InverseComposesToIdentity) {
  RandomLie rand(11);
  for (int i = 0; i < kSe3Trials; ++i) {
    const SE3 X = rand.Transform();
    EXPECT_LT(TransformDistance(X * X.Inverse(), SE3()), 1e-13);
    EXPECT_LT(TransformDistance(X.Inverse() * X, SE3()), 1e-13);
  }
}

TEST(SE3Test, CompositionIsAssociativeAndActsOnPoints) {
  RandomLie rand(12);
  for (int i = 0; i < kSe3Trials; ++i) {
    const SE3 A = rand.Transform(), B = rand.Transform(), C = rand.Transform();
    EXPECT_LT(TransformDistance((A * B) * C, A * (B * C)), 1e-13);
    const Eigen::Vector3d p = rand.Point(2.0);
    EXPECT_LT(((A * B) * p - A * (B * p)).norm(), 1e-13);
    EXPECT_LT((A.Inverse() * (A * p) - p).norm(), 1e-13);
  }
}

TEST(SE3Test, LogOfExpIsIdentity) {
  RandomLie rand(13);
  for (int i = 0; i < kSe3Trials; ++i) {
    const Vector6d xi = RandomTwist(rand);
    EXPECT_LT((SE3::Exp(xi).Log() - xi).cwiseAbs().maxCoeff(), 1e-12) << xi.transpose();
  }
}

TEST(SE3Test, ExpOfLogIsIdentity) {
  RandomLie rand(14);
  for (int i = 0; i < kSe3Trials; ++i) {
    const SE3 X = rand.Transform();
    EXPECT_LT(TransformDistance(SE3::Exp(X.Log()), X), 1e-12);
  }
}

TEST(SE3Test, SmallRotationTwists) {
  for (double angle : {0.0, 1e-10, 1e-6, 9.9e-5, 1.1e-4, 1e-2}) {
    Vector6d xi;
    xi << 0.4, -1.2, 2.0, Eigen::Vector3d(1, 2, -2).normalized() * angle;
    EXPECT_LT((SE3::Exp(xi).Log() - xi).cwiseAbs().maxCoeff(), 1e-12) << angle;
  }
}

TEST(SE3Test, ExpOfPureTranslationAndPureRotation) {
  Vector6d xi = Vector6d::Zero();
  xi.head<3>() << 1, 2, 3;
  EXPECT_LT(TransformDistance(SE3::Exp(xi), SE3::Translation({1, 2, 3})), 1e-15);
  xi.setZero();
  xi[5] = 0.7;
  EXPECT_LT(TransformDistance(SE3::Exp(xi), SE3(SO3::RotZ(0.7), Eigen::Vector3d::Zero())), 1e-15);
}

TEST(SE3Test, ScrewMotionAboutAnOffsetAxis) {
  // Rotating by π/2 about the z axis through (1, 0, 0) maps the origin to (1, −1, 0).
  Vector6d xi;
  const Eigen::Vector3d omega(0, 0, std::numbers::pi / 2), point_on_axis(1, 0, 0);
  xi.head<3>() = -omega.cross(point_on_axis);
  xi.tail<3>() = omega;
  const Eigen::Vector3d origin_moved = SE3::Exp(xi) * Eigen::Vector3d::Zero();
  EXPECT_LT((origin_moved - Eigen::Vector3d(1, -1, 0)).norm(), 1e-15);
}

TEST(SE3Test, InterpolationEndpointsAndMidpoints) {
  RandomLie rand(15);
  for (int i = 0; i < 1000; ++i) {
    const SE3 a = rand.Transform(), b = rand.Transform();
    EXPECT_LT(TransformDistance(SE3::Interpolate(a, b, 0.0), a), 1e-14);
    EXPECT_LT(TransformDistance(SE3::Interpolate(a, b, 1.0), b), 1e-12);
    EXPECT_LT(TransformDistance(SE3::InterpolateScrew(a, b, 0.0), a), 1e-13);
    EXPECT_LT(TransformDistance(SE3::InterpolateScrew(a, b, 1.0), b), 1e-11);
    const SE3 mid = SE3::Interpolate(a, b, 0.5);
    EXPECT_LT((mid.translation() - 0.5 * (a.translation() + b.translation())).norm(), 1e-14);
    EXPECT_NEAR(a.rotation().AngleTo(mid.rotation()), mid.rotation().AngleTo(b.rotation()), 1e-10);
  }
}

TEST(SE3Test, Matrix4IsConsistentWithComposition) {
  RandomLie rand(16);
  const SE3 A = rand.Transform(), B = rand.Transform();
  EXPECT_LT(((A * B).ToMatrix4() - A.ToMatrix4() * B.ToMatrix4()).cwiseAbs().maxCoeff(), 1e-13);
}

}  // namespace
}  // namespace saki::core

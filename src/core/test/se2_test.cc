#include "core/se2.h"

#include <numbers>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/test/lie_test_util.h"

namespace saki::core {
namespace {

using test::RandomLie;
using test::TransformDistance;
constexpr int kSe2Trials = 10000;

double Distance(const SE2& a, const SE2& b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  std::abs(WrapAngle(a.angle() - b.angle())));
}

TEST(SE2Test, WrapAngleRange) {
  EXPECT_DOUBLE_EQ(WrapAngle(std::numbers::pi), std::numbers::pi);
  EXPECT_DOUBLE_EQ(WrapAngle(-std::numbers::pi), std::numbers::pi);
  EXPECT_NEAR(WrapAngle(3 * std::numbers::pi), std::numbers::pi, 1e-15);
  EXPECT_NEAR(WrapAngle(-0.5 * std::numbers::pi - 4 * std::numbers::pi), -0.5 * std::numbers::pi,
              1e-14);
  RandomLie rand(20);
  for (int i = 0; i < kSe2Trials; ++i) {
    const double a = rand.Uniform(-100, 100);
    const double w = WrapAngle(a);
    EXPECT_GT(w, -std::numbers::pi);
    EXPECT_LE(w, std::numbers::pi);
    EXPECT_NEAR(std::remainder(a - w, 2 * std::numbers::pi), 0.0, 1e-12);
  }
}

TEST(SE2Test, InverseAndAssociativity) {
  RandomLie rand(21);
  for (int i = 0; i < kSe2Trials; ++i) {
    const SE2 A = rand.Planar(), B = rand.Planar(), C = rand.Planar();
    EXPECT_LT(Distance(A * A.Inverse(), SE2()), 1e-13);
    EXPECT_LT(Distance((A * B) * C, A * (B * C)), 1e-13);
    const Eigen::Vector2d p(rand.Uniform(-2, 2), rand.Uniform(-2, 2));
    EXPECT_LT(((A * B) * p - A * (B * p)).norm(), 1e-13);
  }
}

TEST(SE2Test, LogOfExpIsIdentity) {
  RandomLie rand(22);
  for (int i = 0; i < kSe2Trials; ++i) {
    const Eigen::Vector3d xi(rand.Uniform(-3, 3), rand.Uniform(-3, 3),
                             rand.Uniform(-std::numbers::pi + 1e-3, std::numbers::pi - 1e-3));
    EXPECT_LT((SE2::Exp(xi).Log() - xi).cwiseAbs().maxCoeff(), 1e-12) << xi.transpose();
  }
  for (double w : {0.0, 1e-12, 1e-7, 9.9e-5, 1.1e-4}) {
    const Eigen::Vector3d xi(0.5, -2.0, w);
    EXPECT_LT((SE2::Exp(xi).Log() - xi).cwiseAbs().maxCoeff(), 1e-12) << w;
  }
}

TEST(SE2Test, ExpOfLogIsIdentity) {
  RandomLie rand(23);
  for (int i = 0; i < kSe2Trials; ++i) {
    const SE2 X = rand.Planar();
    EXPECT_LT(Distance(SE2::Exp(X.Log()), X), 1e-12);
  }
}

TEST(SE2Test, AgreesWithSE3Embedding) {
  RandomLie rand(24);
  for (int i = 0; i < 1000; ++i) {
    const SE2 A = rand.Planar(), B = rand.Planar();
    EXPECT_LT(TransformDistance((A * B).ToSE3(), A.ToSE3() * B.ToSE3()), 1e-13);
    EXPECT_LT(TransformDistance(A.Inverse().ToSE3(), A.ToSE3().Inverse()), 1e-13);
    const Eigen::Vector3d xi(rand.Uniform(-2, 2), rand.Uniform(-2, 2), rand.Uniform(-3, 3));
    SE3::Vector6d xi3;
    xi3 << xi.x(), xi.y(), 0, 0, 0, xi.z();
    EXPECT_LT(TransformDistance(SE2::Exp(xi).ToSE3(), SE3::Exp(xi3)), 1e-13);
    EXPECT_LT(Distance(SE2::FromSE3(A.ToSE3(1.7)), A), 1e-14);
  }
}

TEST(SE2Test, FromSE3DropsRollPitchAndHeight) {
  const SE3 X(SO3::RotZ(0.4) * SO3::RotY(0.3) * SO3::RotX(-0.2), Eigen::Vector3d(1, 2, 3));
  const SE2 P = SE2::FromSE3(X);
  EXPECT_NEAR(P.angle(), 0.4, 1e-15);
  EXPECT_EQ(P.x(), 1.0);
  EXPECT_EQ(P.y(), 2.0);
  EXPECT_THROW(SE2::FromSE3(SE3(SO3::RotY(std::numbers::pi / 2), Eigen::Vector3d::Zero())), Error);
}

TEST(SE2Test, InterpolationTakesTheShortArc) {
  const SE2 a(0, 0, std::numbers::pi - 0.1), b(2, 4, -std::numbers::pi + 0.1);
  const SE2 mid = SE2::Interpolate(a, b, 0.5);
  EXPECT_NEAR(std::abs(mid.angle()), std::numbers::pi, 1e-14);
  EXPECT_NEAR(mid.x(), 1.0, 1e-15);
  EXPECT_NEAR(mid.y(), 2.0, 1e-15);
  EXPECT_LT(Distance(SE2::Interpolate(a, b, 1.0), b), 1e-14);
}

}  // namespace
}  // namespace saki::core

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/so3.h"
#include "perception/support_internal.h"

namespace saki::perception {
namespace {

using Eigen::AngleAxisd;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using internal::LevelOnSupport;
using internal::LevelOnSupports;
using internal::Solid;

constexpr double kDeg = std::numbers::pi / 180;

// An upright entity's box: its centre and extents.
TrackEntity Upright(const char* id, const char* class_name, const Vector3d& centre,
                    const Vector3d& size) {
  TrackEntity e;
  e.id = id;
  e.class_name = class_name;
  e.pose = core::SE3(core::SO3(), centre);
  e.size = size;
  return e;
}

// A table 0.8 x 0.6 m, its top at 0.7 m, centred at (0.5, 0, 0.35).
TrackEntity TableEntity() {
  return Upright("table_0", "table", Vector3d(0.5, 0, 0.35), Vector3d(0.8, 0.6, 0.7));
}

Solid TableSolid() {
  const TrackEntity e = TableEntity();
  return Solid{e.pose.Inverse(), 0.5 * e.size, e.id, 0.7};
}

// A basket on the table: what lies over its footprint is in it, not on the table.
TrackEntity Basket() {
  return Upright("basket_0", "basket", Vector3d(0.75, 0.15, 0.76), Vector3d(0.2, 0.2, 0.12));
}

ObjectShape EraserBox() {
  ObjectShape eraser;
  eraser.kind = ObjectShape::Kind::kBox;
  eraser.size = Vector3d(0.15, 0.05, 0.04);
  return eraser;
}

ObjectShape Can() {
  ObjectShape can;
  can.kind = ObjectShape::Kind::kCylinder;
  can.size = Vector3d(0.033, 0.12, 0);  // radius, height
  return can;
}

// The eraser lying flat, turned 30 degrees about the vertical, then tilted by `tilt` about a
// horizontal axis.
Matrix3d Tilted(double tilt) {
  const Matrix3d yaw = AngleAxisd(30 * kDeg, Vector3d::UnitZ()).toRotationMatrix();
  return AngleAxisd(tilt, Vector3d(1, 2, 0).normalized()).toRotationMatrix() * yaw;
}

double TurnDegrees(const Matrix3d& A, const Matrix3d& B) {
  return AngleAxisd(A.transpose() * B).angle() / kDeg;
}

// Tilted 8 degrees under the hand, its centre 2 cm over the top (the height of a level eraser):
// turned level, its heading kept, its felt straight down.
TEST(LevelOnSupportTest, ABoxTiltedOnTheTableIsTurnedLevel) {
  const std::vector<Solid> solids = {TableSolid()};
  const std::vector<TrackEntity> entities = {TableEntity()};
  const Matrix3d R = Tilted(8 * kDeg);
  const auto level = LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.722), solids, entities);
  ASSERT_TRUE(level.has_value());
  EXPECT_NEAR(TurnDegrees(*level, Tilted(0)), 0, 1e-6);
  EXPECT_NEAR(TurnDegrees(*level, R), 8, 1e-6);
  // Already level: no turn.
  const auto again =
      LevelOnSupport(EraserBox(), *level, Vector3d(0.4, -0.1, 0.722), solids, entities);
  ASSERT_TRUE(again.has_value());
  EXPECT_NEAR(TurnDegrees(*again, *level), 0, 1e-6);
}

TEST(LevelOnSupportTest, LiftedTooHighTiltedTooFarOrElsewhereItIsLeftAsFitted) {
  const std::vector<Solid> solids = {TableSolid()};
  const std::vector<TrackEntity> entities = {TableEntity(), Basket()};
  const Matrix3d R = Tilted(8 * kDeg);
  // Its lowest point, level, within 1 cm of the top (either way) is still on it; 1.5 cm is not.
  EXPECT_TRUE(LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.729), solids, entities));
  EXPECT_TRUE(LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.711), solids, entities));
  EXPECT_FALSE(LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.735), solids, entities));
  // Tilted by more than 0.35 rad: held on its edge, not lying on a face.
  EXPECT_FALSE(
      LevelOnSupport(EraserBox(), Tilted(25 * kDeg), Vector3d(0.4, -0.1, 0.72), solids, entities));
  // Beside the table, and in the basket on it (its floor is the support).
  EXPECT_FALSE(LevelOnSupport(EraserBox(), R, Vector3d(1.0, -0.1, 0.72), solids, entities));
  EXPECT_FALSE(LevelOnSupport(EraserBox(), R, Vector3d(0.75, 0.15, 0.72), solids, entities));
  // No solids (none named, or no horizontal top): nothing to stand on.
  EXPECT_FALSE(LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.72), {}, entities));
  Solid wall = TableSolid();
  wall.top.reset();
  EXPECT_FALSE(LevelOnSupport(EraserBox(), R, Vector3d(0.4, -0.1, 0.72), {wall}, entities));
}

// A can upright (either end down) or on its side: its axis turned straight up (or down) or
// horizontal, its heading kept.
TEST(LevelOnSupportTest, ACylinderStandsUprightOrLiesOnItsSide) {
  const std::vector<Solid> solids = {TableSolid()};
  const std::vector<TrackEntity> entities = {TableEntity()};
  const Matrix3d tilt = AngleAxisd(6 * kDeg, Vector3d::UnitX()).toRotationMatrix();
  auto up = LevelOnSupport(Can(), tilt, Vector3d(0.4, 0, 0.76), solids, entities);
  ASSERT_TRUE(up.has_value());
  EXPECT_NEAR(up->col(2).z(), 1, 1e-9);
  const Matrix3d flipped =
      AngleAxisd(std::numbers::pi, Vector3d::UnitY()).toRotationMatrix() * tilt;
  auto down = LevelOnSupport(Can(), flipped, Vector3d(0.4, 0, 0.76), solids, entities);
  ASSERT_TRUE(down.has_value());
  EXPECT_NEAR(down->col(2).z(), -1, 1e-9);
  // Lying along y, 10 degrees from horizontal, its centre a radius over the top.
  const Vector3d axis = Vector3d(0, std::cos(10 * kDeg), std::sin(10 * kDeg));
  const Matrix3d lying =
      Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
  auto side = LevelOnSupport(Can(), lying, Vector3d(0.4, 0, 0.735), solids, entities);
  ASSERT_TRUE(side.has_value());
  EXPECT_NEAR((side->col(2) - Vector3d::UnitY()).norm(), 0, 1e-9);
  // Upright but its centre 6 cm over the top plus 2 cm: lifted.
  EXPECT_FALSE(LevelOnSupport(Can(), tilt, Vector3d(0.4, 0, 0.785), solids, entities));
}

// Over a track: the measured frames on the table turned level and counted (not those level
// already), the lifted and the bridged ones left alone; a cylinder's axis likewise.
TEST(LevelOnSupportTest, TheFramesOnTheTableAreTurnedAndCounted) {
  const std::vector<Solid> solids = {TableSolid()};
  const std::vector<TrackEntity> entities = {TableEntity()};
  std::vector<TrackFrame> frames;
  const double tilts[] = {0, 3, 8, 5, 4};
  const double heights[] = {0.72, 0.72, 0.722, 0.78, 0.725};
  for (int k = 0; k < 5; ++k) {
    TrackFrame f;
    f.t = 0.1 * k;
    f.position = Vector3d(0.4, -0.1, heights[k]);
    f.rotation = RotationObserved::kFull;
    f.orientation = Eigen::Quaterniond(Tilted(tilts[k] * kDeg));
    f.measured = k != 4;
    frames.push_back(f);
  }
  const LevelledOnSupport levelled = LevelOnSupports(EraserBox(), solids, entities, frames);
  EXPECT_EQ(levelled.frames, 2);
  EXPECT_NEAR(levelled.max_turn / kDeg, 8, 1e-6);
  EXPECT_NEAR(TurnDegrees(frames[1].orientation->toRotationMatrix(), Tilted(0)), 0, 1e-6);
  EXPECT_NEAR(TurnDegrees(frames[2].orientation->toRotationMatrix(), Tilted(0)), 0, 1e-6);
  EXPECT_NEAR(TurnDegrees(frames[3].orientation->toRotationMatrix(), Tilted(5 * kDeg)), 0, 1e-9);
  EXPECT_NEAR(TurnDegrees(frames[4].orientation->toRotationMatrix(), Tilted(4 * kDeg)), 0, 1e-9);
  EXPECT_EQ(frames[2].position, Vector3d(0.4, -0.1, 0.722));  // the centre stays

  TrackFrame can;
  can.position = Vector3d(0.4, 0, 0.76);
  can.rotation = RotationObserved::kAxis;
  can.axis = Vector3d(0, std::sin(4 * kDeg), std::cos(4 * kDeg));
  std::vector<TrackFrame> cans = {can};
  EXPECT_EQ(LevelOnSupports(Can(), solids, entities, cans).frames, 1);
  EXPECT_NEAR((*cans[0].axis - Vector3d::UnitZ()).norm(), 0, 1e-9);
  EXPECT_FALSE(cans[0].orientation.has_value());
}

}  // namespace
}  // namespace saki::perception

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "core/so3.h"
#include "perception/recover.h"

namespace saki::perception {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

// A board on a wall 1 m ahead (its face toward the camera at the origin, -x; 2 cm thick, its
// surface at x = 0.99), and an eraser (15 x 5 x 4 cm, its felt on -z) pressed on it.
TrackEntity Board() {
  TrackEntity board;
  board.id = "board_0";
  board.class_name = "board";
  Matrix3d R;
  R.col(0) = Vector3d(0, 0, 1);
  R.col(1) = Vector3d(0, 1, 0);
  R.col(2) = Vector3d(-1, 0, 0);
  board.pose = core::SE3(core::SO3::FromMatrix(R), Vector3d(1.0, 0, 1.2));
  board.size = Vector3d(0.6, 0.6, 0.02);
  return board;
}

ObjectShape Eraser() {
  ObjectShape eraser;
  eraser.kind = ObjectShape::Kind::kBox;
  eraser.size = Vector3d(0.15, 0.05, 0.04);
  eraser.contact_normal = Vector3d(0, 0, -1);
  return eraser;
}

// The felt on the board: the eraser's -z toward +x, its long axis vertical.
Matrix3d FeltOnBoard() {
  Matrix3d R;
  R.col(0) = Vector3d(0, 0, 1);
  R.col(1) = Vector3d(0, 1, 0);
  R.col(2) = Vector3d(-1, 0, 0);
  return R;
}

TrackFrame Frame(double t, const Matrix3d& R, double x) {
  TrackFrame f;
  f.t = t;
  f.position = Vector3d(x, 0.05, 1.2);
  f.rotation = RotationObserved::kFull;
  f.orientation = Eigen::Quaterniond(R);
  f.measured = true;
  return f;
}

double Degrees(const Matrix3d& A, const Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle() * 180 / std::numbers::pi;
}

// The fits rolled a quarter turn about the long axis (a 5 cm side on the board instead of the
// felt) from 0.1 s before the eraser reached the board: the pressed frame is turned onto its
// felt, the two frames before it that followed the same fit get the same turn, and neither the
// frame before them (a turn of 45 degrees from theirs) nor the one after a 0.4 s gap does.
TEST(PressOnPlatesTest, TheTurnOntoTheFeltGoesOnToTheFramesThatFollowedTheSameFit) {
  const Matrix3d roll = Eigen::AngleAxisd(std::numbers::pi / 2, Vector3d::UnitX()).matrix();
  const Matrix3d rolled = FeltOnBoard() * roll;
  const Matrix3d nudged = rolled * core::SO3::Exp(Vector3d(0.02, -0.03, 0.01)).matrix();
  const Matrix3d apart =
      rolled * Eigen::AngleAxisd(std::numbers::pi / 4, Vector3d::UnitY()).matrix();
  std::vector<TrackFrame> frames = {
      Frame(0.0, apart, 0.90),     // no longer the same fit
      Frame(0.033, nudged, 0.92),  // approaching, 4.5 cm off the board
      Frame(0.067, rolled, 0.94),  // 2.5 cm off
      Frame(0.1, rolled, 0.965),   // a 5 cm side on the surface
      Frame(0.5, rolled, 0.90),    // after a gap
  };
  frames.insert(frames.begin() + 2, Frame(0.05, rolled, 0.93));
  frames[2].measured = false;  // an unmeasured frame in between is passed over
  const std::vector<TrackFrame> before = frames;

  const PressedOnPlate pressed = PressOnPlates(Eraser(), {Board()}, frames);
  EXPECT_EQ(pressed.flush, 1);
  EXPECT_EQ(pressed.contact_turned, 1);
  EXPECT_EQ(pressed.carried, 2);

  // The pressed frame: its felt on the surface.
  const Matrix3d pressed_R = frames[4].orientation->toRotationMatrix();
  EXPECT_LT(Degrees(pressed_R, FeltOnBoard()), 1e-6);
  EXPECT_NEAR(frames[4].position.x(), 0.99 - 0.02, 1e-9);
  // The two before it: turned by the same turn in the object's frame, positions kept.
  for (const std::size_t k : {std::size_t{1}, std::size_t{3}}) {
    const Matrix3d R = frames[k].orientation->toRotationMatrix();
    const Matrix3d fitted = before[k].orientation->toRotationMatrix();
    EXPECT_LT(Degrees(R, fitted * roll.transpose()), 1e-6) << "frame " << k;
    EXPECT_EQ(frames[k].position, before[k].position);
  }
  // The others unchanged.
  for (const std::size_t k : {std::size_t{0}, std::size_t{2}, std::size_t{5}}) {
    EXPECT_TRUE(frames[k].orientation->isApprox(*before[k].orientation)) << "frame " << k;
    EXPECT_EQ(frames[k].position, before[k].position);
  }
}

// Pressed with its felt already on the board (a few degrees off flush): turned flush, nothing
// carried; a cylinder (axis only) is left alone.
TEST(PressOnPlatesTest, AFeltAlreadyOnTheBoardIsOnlyTurnedFlush) {
  const Matrix3d tilted = FeltOnBoard() * core::SO3::Exp(Vector3d(0.05, 0.04, 0)).matrix();
  std::vector<TrackFrame> frames = {Frame(0.0, tilted, 0.95), Frame(0.033, tilted, 0.97)};
  const PressedOnPlate pressed = PressOnPlates(Eraser(), {Board()}, frames);
  EXPECT_EQ(pressed.flush, 1);
  EXPECT_EQ(pressed.contact_turned, 0);
  EXPECT_EQ(pressed.carried, 0);
  EXPECT_LT(Degrees(frames[1].orientation->toRotationMatrix(), FeltOnBoard()), 1e-6);
  EXPECT_TRUE(frames[0].orientation->isApprox(Eigen::Quaterniond(tilted)));

  ObjectShape can;
  can.size = Vector3d(0.033, 0.12, 0);
  std::vector<TrackFrame> axes = {Frame(0.0, tilted, 0.97)};
  axes[0].rotation = RotationObserved::kAxis;
  axes[0].orientation.reset();
  axes[0].axis = Vector3d::UnitZ();
  EXPECT_EQ(PressOnPlates(can, {Board()}, axes).flush, 0);
}

}  // namespace
}  // namespace saki::perception

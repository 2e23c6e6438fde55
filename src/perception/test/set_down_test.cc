#include <cmath>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "perception/recover.h"

namespace saki::perception {
namespace {

using Eigen::Vector3d;

const Vector3d kRest(0.3, -0.2, 0.8);

// At 30 Hz: an arrival descending onto kRest from 12 cm above and 6 cm aside (1 s, decelerating),
// a stay of 0.5 s held by the hand and read 4 mm high and 2 mm aside (one fit 15 mm high, one
// frame unmeasured), then the rest after the release, already set to kRest (4 frames).
struct Recording {
  std::vector<TrackFrame> frames;
  std::vector<bool> touched;
  std::size_t rest_first = 0;
};

// The held fits lean 3 degrees; the rest stands upright.
const Vector3d kLeaning = Vector3d(std::sin(0.05), 0, std::cos(0.05));

Recording SetDownRecording() {
  Recording r;
  const Vector3d bias(0, 0.002, 0.004);
  auto add = [&](const Vector3d& p, bool touched, bool measured = true) {
    TrackFrame f;
    f.t = r.frames.size() / 30.0;
    f.position = p;
    f.measured = measured;
    if (measured) {
      f.rotation = RotationObserved::kAxis;
      f.axis = touched ? kLeaning : Vector3d::UnitZ();
    }
    r.frames.push_back(f);
    r.touched.push_back(touched);
  };
  for (int k = 0; k < 30; ++k) {
    const double u = 1 - k / 30.0;  // 1 → 1/30
    add(kRest + u * u * Vector3d(0.06, 0, 0.12) + bias, true);
  }
  for (int k = 0; k < 15; ++k) {
    const Vector3d outlier = k == 6 ? Vector3d(0, 0, 0.011) : Vector3d::Zero();
    add(kRest + bias + outlier, true, k != 9);
  }
  r.rest_first = r.frames.size();
  for (int k = 0; k < 4; ++k) add(kRest, false);
  return r;
}

TEST(SetDownTest, TheHeldStayTakesTheRestAndTheArrivalFadesIntoIt) {
  Recording r = SetDownRecording();
  const std::vector<TrackFrame> before = r.frames;
  const SetDown s = SetDownOntoRest(r.frames, r.touched, r.rest_first);
  const TrackFrame rest = r.frames[r.rest_first];
  // The stay: the 14 measured held frames, the outlier among them, and the last arriving frames
  // already within 1 cm of the rest.
  EXPECT_GE(s.stay, 16);
  EXPECT_NEAR(s.offset.y(), -0.002, 1e-12);
  EXPECT_NEAR(s.offset.z(), -0.004, 1e-12);
  EXPECT_NEAR(s.offset.x(), 0, 1e-12);
  EXPECT_GT(s.shifted, 0);
  int unchanged = 0;
  double last_shift = 0;
  for (std::size_t k = 0; k < r.rest_first; ++k) {
    const TrackFrame& f = r.frames[k];
    if (!f.measured) {
      EXPECT_EQ(f.position, before[k].position) << "frame " << k << " (unmeasured)";
      continue;
    }
    const double from_rest = (before[k].position - kRest).norm();
    const double shift = (f.position - before[k].position).norm();
    if (from_rest >= 0.05) {
      EXPECT_EQ(f.position, before[k].position) << "frame " << k << " (the approach)";
      ++unchanged;
    } else if (k >= 30 || from_rest < 0.01) {  // held, or arrived
      EXPECT_EQ(f.position, kRest) << "frame " << k << " (held in the stay)";
      EXPECT_EQ(f.axis, rest.axis) << "frame " << k << " (held in the stay)";
    } else {
      // Arriving: moved along the offset only, by no more than it, more as it nears the rest.
      EXPECT_LE(shift, s.offset.norm() + 1e-15) << "frame " << k;
      EXPECT_LT((f.position - before[k].position).cross(s.offset).norm(), 1e-12) << "frame " << k;
      EXPECT_GE(shift, last_shift - 1e-15) << "frame " << k;
      EXPECT_EQ(f.axis, kLeaning) << "frame " << k << " (arriving: its fitted rotation)";
      last_shift = shift;
    }
  }
  EXPECT_GT(unchanged, 5);
  for (std::size_t k = r.rest_first; k < r.frames.size(); ++k) {
    EXPECT_EQ(r.frames[k].position, kRest) << "frame " << k << " (the rest is not touched)";
  }
}

TEST(SetDownTest, ADropIsNotASetDown) {
  // Held still 4 cm above where it comes to rest, let go, and falls there untouched.
  Recording r;
  auto add = [&](const Vector3d& p, bool touched) {
    TrackFrame f;
    f.t = r.frames.size() / 30.0;
    f.position = p;
    r.frames.push_back(f);
    r.touched.push_back(touched);
  };
  for (int k = 0; k < 15; ++k) add(kRest + Vector3d(0, 0, 0.04), true);
  for (int k = 1; k <= 4; ++k) add(kRest + Vector3d(0, 0, 0.04 - 0.01 * k), false);
  for (int k = 0; k < 3; ++k) add(kRest + Vector3d(0, 0, 0.002), false);  // settling, untouched
  r.rest_first = r.frames.size();
  for (int k = 0; k < 4; ++k) add(kRest, false);
  const std::vector<TrackFrame> before = r.frames;
  const SetDown s = SetDownOntoRest(r.frames, r.touched, r.rest_first);
  EXPECT_EQ(s.stay, 0);
  EXPECT_EQ(s.shifted, 0);
  for (std::size_t k = 0; k < r.frames.size(); ++k) {
    EXPECT_EQ(r.frames[k].position, before[k].position) << "frame " << k;
  }
}

TEST(SetDownTest, MismatchedInputsAreRefused) {
  Recording r = SetDownRecording();
  std::vector<bool> short_touched(r.touched.begin(), r.touched.end() - 1);
  EXPECT_THROW(SetDownOntoRest(r.frames, short_touched, r.rest_first), Error);
  EXPECT_THROW(SetDownOntoRest(r.frames, r.touched, r.frames.size()), Error);
}

}  // namespace
}  // namespace saki::perception

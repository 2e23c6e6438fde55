#include "perception/stereo.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "perception/demonstration.h"
#include "perception/stereo_internal.h"

namespace saki::perception {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("saki_perception_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

template <class F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PfmTest, RoundTripKeepsValuesAndInvalidPixels) {
  DisparityMap d(7, 5);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 7; ++u) d.at(u, v) = (u + v) % 3 == 0 ? INFINITY : 0.25f * (u + 10 * v);
  }
  d.at(0, 1) = 0;  // non-positive disparities read back as invalid
  const fs::path file = TestDir("pfm") / "d.pfm";
  WritePfm(file, d);
  const DisparityMap back = ReadPfm(file);
  ASSERT_EQ(back.width, 7);
  ASSERT_EQ(back.height, 5);
  for (int v = 0; v < 5; ++v) {
    for (int u = 0; u < 7; ++u) {
      if (u == 0 && v == 1) {
        EXPECT_FALSE(DisparityMap::Valid(back.at(u, v)));
      } else if ((u + v) % 3 == 0) {
        EXPECT_TRUE(std::isinf(back.at(u, v)));
      } else {
        EXPECT_EQ(back.at(u, v), d.at(u, v));
      }
    }
  }
}

TEST(PfmTest, ReadsBigEndianBottomUpRows) {
  const fs::path file = TestDir("pfm_be") / "be.pfm";
  {
    std::ofstream out(file, std::ios::binary);
    out << "Pf\n2 2\n1.0\n";
    // Rows bottom to top, big-endian: bottom row (1, 2), top row (3, 4).
    for (float value : {1.0f, 2.0f, 3.0f, 4.0f}) {
      std::uint32_t bits;
      std::memcpy(&bits, &value, 4);
      bits = __builtin_bswap32(bits);
      out.write(reinterpret_cast<const char*>(&bits), 4);
    }
  }
  const DisparityMap d = ReadPfm(file);
  EXPECT_EQ(d.at(0, 0), 3.0f);
  EXPECT_EQ(d.at(1, 0), 4.0f);
  EXPECT_EQ(d.at(0, 1), 1.0f);
  EXPECT_EQ(d.at(1, 1), 2.0f);
}

TEST(PfmTest, BadFilesNameTheProblem) {
  const fs::path dir = TestDir("pfm_bad");
  std::ofstream(dir / "colour.pfm") << "PF\n2 2\n-1\n";
  EXPECT_THAT(ErrorOf([&] { ReadPfm(dir / "colour.pfm"); }), HasSubstr("not a single-channel PFM"));
  std::ofstream(dir / "short.pfm") << "Pf\n4 4\n-1\nabc";
  EXPECT_THAT(ErrorOf([&] { ReadPfm(dir / "short.pfm"); }), HasSubstr("file ends early"));
  EXPECT_THAT(ErrorOf([&] { ReadPfm(dir / "none.pfm"); }), HasSubstr("cannot read"));
}

// A random-texture pair whose right image is the left one shifted by `shift` pixels.
void WriteShiftedPair(const fs::path& dir, int shift) {
  std::mt19937 rng(3);
  cv::Mat texture(60, 200, CV_8U);
  for (int v = 0; v < texture.rows; ++v) {
    for (int u = 0; u < texture.cols; ++u) texture.at<std::uint8_t>(v, u) = rng() % 256;
  }
  cv::Mat left, right;
  cv::resize(texture, left, cv::Size(400, 120), 0, 0, cv::INTER_LINEAR);
  right = cv::Mat(left.size(), CV_8U);
  for (int v = 0; v < left.rows; ++v) {
    for (int u = 0; u < left.cols; ++u) {
      right.at<std::uint8_t>(v, u) = left.at<std::uint8_t>(v, std::min(left.cols - 1, u + shift));
    }
  }
  cv::imwrite((dir / "left.png").string(), left);
  cv::imwrite((dir / "right.png").string(), right);
}

TEST(StereoTest, ConstantShiftIsRecoveredToAQuarterPixel) {
  const fs::path dir = TestDir("shift");
  WriteShiftedPair(dir, 23);
  StereoOptions options;
  options.num_disparities = 48;
  const DisparityMap d = ComputeDisparity(dir / "left.png", dir / "right.png", options);
  int valid = 0, checked = 0;
  for (int v = 10; v < d.height - 10; ++v) {
    // Every pixel whose match lies inside the right image (u ≥ 23), away from the borders.
    for (int u = 30; u < d.width - 10; ++u) {
      ++checked;
      if (!DisparityMap::Valid(d.at(u, v))) continue;
      ++valid;
      EXPECT_NEAR(d.at(u, v), 23.0, 0.25) << "at (" << u << ", " << v << ")";
    }
  }
  EXPECT_GT(valid, 0.95 * checked);
}

TEST(StereoTest, OptionsAndSizesAreChecked) {
  const fs::path dir = TestDir("stereo_bad");
  WriteShiftedPair(dir, 5);
  StereoOptions o;
  o.num_disparities = 40;
  EXPECT_THAT(ErrorOf([&] { CheckStereoOptions(o); }), HasSubstr("multiple of 16 (found 40)"));
  o = {};
  o.block_size = 4;
  EXPECT_THAT(ErrorOf([&] { CheckStereoOptions(o); }), HasSubstr("block_size must be odd"));
  cv::imwrite((dir / "small.png").string(), cv::Mat(10, 10, CV_8U, cv::Scalar(7)));
  EXPECT_THAT(ErrorOf([&] { ComputeDisparity(dir / "left.png", dir / "small.png"); }),
              HasSubstr("small.png is 10x10"));
  std::ofstream(dir / "text.png") << "not an image";
  EXPECT_THAT(ErrorOf([&] { ComputeDisparity(dir / "left.png", dir / "text.png"); }),
              HasSubstr("text.png: not an image OpenCV can read"));
}

TEST(DemonstrationTest, CalibrationChecksNameFieldAndValue) {
  const fs::path dir = TestDir("calibration");
  StereoCalibration c;
  c.width = 640;
  c.height = 480;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.baseline = 0.12;
  SaveStereoCalibration(dir / "ok.json", c);
  const StereoCalibration back = LoadStereoCalibration(dir / "ok.json");
  EXPECT_EQ(back.fx, 500);
  EXPECT_EQ(back.baseline, 0.12);
  EXPECT_FALSE(back.raw.has_value());
  std::ofstream(dir / "bad.json")
      << R"({"format": "saki.stereo_calibration.v1", "width": 640, "height": 480, "fx": -5,
             "fy": 500, "cx": 900, "cy": 239.5, "baseline": 0.12, "rms_reprojection": 0,
             "raw": null})";
  const std::string e = ErrorOf([&] { LoadStereoCalibration(dir / "bad.json"); });
  EXPECT_THAT(e, HasSubstr("bad.json: /fx"));
  std::ofstream(dir / "cx.json")
      << R"({"format": "saki.stereo_calibration.v1", "width": 640, "height": 480, "fx": 5,
             "fy": 500, "cx": 900, "cy": 239.5, "baseline": 0.12, "rms_reprojection": 0,
             "raw": null})";
  EXPECT_THAT(ErrorOf([&] { LoadStereoCalibration(dir / "cx.json"); }),
              HasSubstr("cx.json: /cx: principal point outside the image width (found 900)"));
}

TEST(DemonstrationTest, CameraPosesRoundTripAndRejectDisorder) {
  const fs::path dir = TestDir("poses");
  std::vector<CameraPose> poses;
  for (int k = 0; k < 3; ++k) {
    poses.push_back(
        {k, 0.1 * k,
         core::SE3(core::SO3::FromMatrix(
                       Eigen::AngleAxisd(0.3 * k, Eigen::Vector3d::UnitY()).toRotationMatrix()),
                   Eigen::Vector3d(k, 2, 3))});
  }
  WriteCameraPoses(dir / "p.jsonl", poses);
  const std::vector<CameraPose> back = ReadCameraPoses(dir / "p.jsonl");
  ASSERT_EQ(back.size(), 3u);
  EXPECT_LT((back[2].X_WC.translation() - poses[2].X_WC.translation()).norm(), 1e-12);
  EXPECT_LT((back[2].X_WC.rotation().matrix() - poses[2].X_WC.rotation().matrix()).norm(), 1e-9);
  std::ofstream(dir / "bad.jsonl")
      << R"({"frame": 0, "t": 0.0, "pose": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0]}})"
      << "\n"
      << R"({"frame": 1, "t": 0.0, "pose": {"position": [0, 0, 0], "orientation": [1, 0, 0, 0]}})"
      << "\n";
  EXPECT_THAT(ErrorOf([&] { ReadCameraPoses(dir / "bad.jsonl"); }),
              HasSubstr("bad.jsonl:2: time 0.000000 s does not follow 0.000000 s"));
  std::ofstream(dir / "missing.jsonl") << R"({"frame": 0, "t": 0.0})"
                                       << "\n";
  EXPECT_THAT(ErrorOf([&] { ReadCameraPoses(dir / "missing.jsonl"); }),
              HasSubstr("missing.jsonl:1"));
}

TEST(DemonstrationTest, FolderProblemsAreNamed) {
  const fs::path dir = TestDir("folder");
  EXPECT_THAT(ErrorOf([&] { OpenDemonstration(dir / "none"); }), HasSubstr("does not exist"));
  EXPECT_THAT(ErrorOf([&] { OpenDemonstration(dir); }), HasSubstr("calibration.json is missing"));
  StereoCalibration c;
  c.width = 400;
  c.height = 120;
  c.fx = c.fy = 300;
  c.cx = 199.5;
  c.cy = 59.5;
  c.baseline = 0.1;
  SaveStereoCalibration(dir / "calibration.json", c);
  WriteCameraPoses(dir / "camera_poses.jsonl", {{0, 0.0, core::SE3()}, {1, 0.1, core::SE3()}});
  fs::create_directories(dir / "frames");
  WriteShiftedPair(dir / "frames", 4);
  fs::rename(dir / "frames" / "left.png", dir / "frames" / "000000_left.png");
  fs::rename(dir / "frames" / "right.png", dir / "frames" / "000000_right.png");
  fs::copy_file(dir / "frames" / "000000_left.png", dir / "frames" / "000001_left.png");
  EXPECT_THAT(ErrorOf([&] { OpenDemonstration(dir); }),
              HasSubstr("000001_right.png is missing (frame 000001 has a left image)"));
  fs::copy_file(dir / "frames" / "000000_right.png", dir / "frames" / "000001_right.png");
  EXPECT_THAT(ErrorOf([&] { OpenDemonstration(dir); }), HasSubstr("masks is missing"));
  fs::create_directories(dir / "masks" / "can_0");
  const Demonstration demo = OpenDemonstration(dir);
  EXPECT_EQ(demo.frames, (std::vector<int>{0, 1}));
  EXPECT_EQ(demo.mask_ids, (std::vector<std::string>{"can_0"}));
  EXPECT_FALSE(demo.has_disparity);
}

TEST(DemonstrationTest, ClassOfIdDropsTheIndex) {
  EXPECT_EQ(ClassOfId("bin_0"), "bin");
  EXPECT_EQ(ClassOfId("paper_cup_12"), "paper_cup");
  EXPECT_EQ(ClassOfId("cup"), "cup");
  EXPECT_EQ(ClassOfId("cup_a"), "cup_a");
  EXPECT_EQ(ClassOfId("_3"), "_3");
}

}  // namespace
}  // namespace saki::perception

#include "perception/recover.h"

namespace saki::perception {
namespace {

// Points on the faces of a box (or cylinder) that a camera above and to the side sees.
std::vector<Eigen::Vector3d> VisibleBoxPoints(const Eigen::Vector3d& size, const core::SE3& X,
                                              std::mt19937& rng) {
  std::normal_distribution<> noise(0, 0.002);
  std::uniform_real_distribution<> u(-0.5, 0.5);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 300; ++i) {
    Eigen::Vector3d q(u(rng) * size.x(), u(rng) * size.y(), u(rng) * size.z());
    if (i % 2) {
      q.z() = 0.5 * size.z();  // top
    } else {
      q.y() = -0.5 * size.y();  // the side toward the camera
    }
    out.push_back(X * q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return out;
}

TEST(ShapeFitTest, BoxFromTwoVisibleFaces) {
  std::mt19937 rng(4);
  const Eigen::Vector3d size(0.15, 0.05, 0.04);
  const core::SE3 truth(
      core::SO3::FromMatrix(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
      Eigen::Vector3d(0.1, -0.2, 0.77));
  const auto points = VisibleBoxPoints(size, truth, rng);
  ObjectShape shape;
  shape.kind = ObjectShape::Kind::kBox;
  shape.size = size;
  // From 2 cm and 10 degrees off.
  const core::SE3 start(
      core::SO3::FromMatrix(Eigen::AngleAxisd(0.87, Eigen::Vector3d::UnitZ()).toRotationMatrix()),
      truth.translation() + Eigen::Vector3d(0.015, 0.01, 0.01));
  double rms = 0;
  const core::SE3 fit = FitShape(shape, points, start, &rms);
  EXPECT_LT((fit.translation() - truth.translation()).norm(), 0.003);
  const double angle =
      Eigen::AngleAxisd(fit.rotation().matrix().transpose() * truth.rotation().matrix()).angle();
  EXPECT_LT(angle, 0.03);
  EXPECT_LT(rms, 0.003);
}

// Looking into an upright cup from above and in front: the near outer wall, the rim and the far
// inner wall, plus a fifth of the points floating up to 12 mm over the opening near the near rim
// (block matching carries the rim's depth up over the dark interior; pouring recordings). They
// tilt the fit less than 3 degrees (weighed like the others: 6.2; without them: under 1.5).
TEST(ShapeFitTest, PointsFloatingOverAVesselsOpeningDoNotTiltIt) {
  std::mt19937 rng(7);
  std::normal_distribution<> noise(0, 0.0015);
  std::uniform_real_distribution<> u(0, 1);
  ObjectShape shape;
  shape.kind = ObjectShape::Kind::kCylinder;
  shape.size = Eigen::Vector3d(0.04, 0.1, 0);
  shape.inner_radius = 0.035;
  shape.bottom_thickness = 0.005;
  const double R = 0.04, r_in = 0.035, h = 0.05;
  const core::SE3 truth(core::SO3(), Eigen::Vector3d(0.2, -0.1, 0.85));
  std::vector<Eigen::Vector3d> points;
  // The camera looks along +y and down: the near side is -y.
  auto Around = [&](double spread) { return -M_PI / 2 + spread * (2 * u(rng) - 1); };
  for (int i = 0; i < 400; ++i) {
    Eigen::Vector3d q;
    if (i < 200) {  // near outer wall
      const double a = Around(1.3);
      q = Eigen::Vector3d(R * std::cos(a), R * std::sin(a), h * (2 * u(rng) - 1));
    } else if (i < 260) {  // rim top
      const double a = Around(M_PI), r = r_in + (R - r_in) * u(rng);
      q = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), h);
    } else if (i < 320) {  // far inner wall, upper half
      const double a = M_PI / 2 + 1.2 * (2 * u(rng) - 1);
      q = Eigen::Vector3d(r_in * std::cos(a), r_in * std::sin(a), h * u(rng));
    } else {  // floating over the opening, near side
      const double a = Around(0.9), r = 0.027 + 0.007 * u(rng);
      q = Eigen::Vector3d(r * std::cos(a), r * std::sin(a), h + 0.012 * u(rng));
    }
    points.push_back(truth * q + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  const core::SE3 start(
      core::SO3::FromMatrix(Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitX()).toRotationMatrix()),
      truth.translation() + Eigen::Vector3d(0.004, 0.005, 0.005));
  const core::SE3 fit = FitShape(shape, points, start, nullptr);
  const Eigen::Vector3d axis = fit.rotation().matrix().col(2);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(axis.z()))), 3 * M_PI / 180) << axis.transpose();
  EXPECT_LT((fit.translation() - truth.translation()).norm(), 0.005);
}

}  // namespace
}  // namespace saki::perception

namespace saki::perception {
namespace {

// A step between adjacent disparities marks the pixels within the margin on both sides; a
// sloped surface (a table seen obliquely: 0.3 px per pixel) and the edge of an invalid region
// mark nothing.
TEST(DepthStepsTest, MarksStepsNotSlopesNorInvalidPixels) {
  const float inf = std::numeric_limits<float>::infinity();
  cv::Mat d(40, 60, CV_32F);
  for (int v = 0; v < d.rows; ++v) {
    for (int u = 0; u < d.cols; ++u) {
      d.at<float>(v, u) = u < 30 ? 40.0f + 0.3f * v : 44.0f + 0.3f * v;  // a 4 px step at u = 30
      if (v >= 30) d.at<float>(v, u) = u < 10 ? inf : 20.0f;             // invalid beside flat
    }
  }
  const cv::Mat steps = internal::DepthSteps(d, 1.0, 3);
  ASSERT_EQ(steps.size(), d.size());
  // Rows 0-26 hold only the step (the flat bottom band starts 3 px below row 29).
  for (int u = 0; u < d.cols; ++u) {
    const bool near_step = u >= 26 && u <= 33;  // the step's pixels 29 and 30, grown by 3
    EXPECT_EQ(steps.at<std::uint8_t>(10, u) != 0, near_step) << "u = " << u;
  }
  // The bottom band meets the sloped band at row 29/30 (a jump of 28.7 - 20 px): marked.
  EXPECT_NE(steps.at<std::uint8_t>(31, 40), 0);
  // Far from any step inside the flat band, and beside the invalid pixels: not marked.
  EXPECT_EQ(steps.at<std::uint8_t>(38, 40), 0);
  EXPECT_EQ(steps.at<std::uint8_t>(38, 10), 0);
  EXPECT_EQ(steps.at<std::uint8_t>(38, 11), 0);
  // step <= 0 switches the filter off.
  EXPECT_EQ(cv::countNonZero(internal::DepthSteps(d, 0.0, 3)), 0);
}

}  // namespace
}  // namespace saki::perception

#include "perception/calibration.h"

#include <glob.h>

#include <algorithm>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/format.h"
#include "perception/stereo_internal.h"

namespace saki::perception {
namespace {

namespace fs = std::filesystem;

Eigen::VectorXd Flatten(const cv::Mat& m) {
  cv::Mat d;
  m.convertTo(d, CV_64F);
  Eigen::VectorXd v(static_cast<long>(d.total()));
  for (int i = 0; i < static_cast<int>(d.total()); ++i) v[i] = d.at<double>(i / d.cols, i % d.cols);
  return v;
}

cv::Mat Unflatten(const Eigen::VectorXd& v, int rows, int cols) {
  cv::Mat m(rows, cols, CV_64F);
  for (int i = 0; i < rows * cols; ++i) m.at<double>(i / cols, i % cols) = v[i];
  return m;
}

bool FindCorners(const cv::Mat& grey, const cv::Size& pattern, std::vector<cv::Point2f>* corners) {
  const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (!cv::findChessboardCorners(grey, pattern, *corners, flags)) return false;
  cv::cornerSubPix(grey, *corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 1e-3));
  return true;
}

}  // namespace

std::vector<Eigen::Vector2d> FindChessboard(const fs::path& image, const ChessboardOptions& board) {
  std::vector<cv::Point2f> corners;
  std::vector<Eigen::Vector2d> out;
  if (!FindCorners(internal::ReadGrey(image), cv::Size(board.columns, board.rows), &corners)) {
    return out;
  }
  for (const cv::Point2f& c : corners) out.emplace_back(c.x, c.y);
  return out;
}

std::vector<fs::path> MatchFiles(const std::string& pattern) {
  glob_t g{};
  const int rc = glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<fs::path> files;
  if (rc == 0) {
    for (std::size_t i = 0; i < g.gl_pathc; ++i) files.emplace_back(g.gl_pathv[i]);
  }
  globfree(&g);
  SAKI_THROW_UNLESS(!files.empty(), "no file matches \"" + pattern + "\"");
  std::sort(files.begin(), files.end());
  return files;
}

StereoCalibrationResult CalibrateStereo(const std::vector<fs::path>& left,
                                        const std::vector<fs::path>& right,
                                        const ChessboardOptions& board) {
  SAKI_THROW_UNLESS(board.columns >= 2 && board.rows >= 2 && board.columns != board.rows,
                    core::Format("calibrate: the board needs at least 2 x 2 inner corners and "
                                 "different counts along its two sides, so its orientation is "
                                 "unambiguous (found %dx%d)",
                                 board.columns, board.rows));
  SAKI_THROW_UNLESS(
      board.square > 0 && std::isfinite(board.square),
      core::Format("calibrate: square size must be positive (found %g m)", board.square));
  SAKI_THROW_UNLESS(
      left.size() == right.size(),
      core::Format("calibrate: %zu left images but %zu right images", left.size(), right.size()));
  const cv::Size pattern(board.columns, board.rows);
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.columns; ++c) {
      object.emplace_back(float(c * board.square), float(r * board.square), 0.0f);
    }
  }
  StereoCalibrationResult result;
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> left_points, right_points;
  cv::Size size;
  for (std::size_t i = 0; i < left.size(); ++i) {
    const cv::Mat l = internal::ReadGrey(left[i]), r = internal::ReadGrey(right[i]);
    SAKI_THROW_UNLESS(l.size() == r.size(),
                      core::Format("%s is %dx%d but %s is %dx%d", left[i].c_str(), l.cols, l.rows,
                                   right[i].c_str(), r.cols, r.rows));
    if (size.empty()) size = l.size();
    SAKI_THROW_UNLESS(l.size() == size,
                      core::Format("%s is %dx%d, the first pair %dx%d: one camera has one size",
                                   left[i].c_str(), l.cols, l.rows, size.width, size.height));
    std::vector<cv::Point2f> lc, rc;
    const bool found_left = FindCorners(l, pattern, &lc);
    const bool found_right = found_left && FindCorners(r, pattern, &rc);
    if (!found_left || !found_right) {
      result.skipped.push_back(left[i].string() + ": board not found in the " +
                               (found_left ? "right" : "left") + " image");
      continue;
    }
    objects.push_back(object);
    left_points.push_back(lc);
    right_points.push_back(rc);
    result.used.push_back(left[i].string());
  }
  SAKI_THROW_UNLESS(objects.size() >= 4,
                    core::Format("calibrate: the %dx%d board was found in both images of only "
                                 "%zu of %zu pairs; at least 4 are needed",
                                 board.columns, board.rows, objects.size(), left.size()));
  cv::Mat K1, D1, K2, D2, R, T, E, F;
  std::vector<cv::Mat> rvecs, tvecs;
  try {
    cv::calibrateCamera(objects, left_points, size, K1, D1, rvecs, tvecs);
    cv::calibrateCamera(objects, right_points, size, K2, D2, rvecs, tvecs);
    result.rms = cv::stereoCalibrate(
        objects, left_points, right_points, K1, D1, K2, D2, size, R, T, E, F,
        cv::CALIB_USE_INTRINSIC_GUESS,
        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-6));
  } catch (const cv::Exception& e) {
    throw Error(std::string("calibrate: OpenCV failed: ") + e.what());
  }
  cv::Mat R1, R2, P1, P2, Q;
  cv::stereoRectify(K1, D1, K2, D2, size, R, T, R1, R2, P1, P2, Q, cv::CALIB_ZERO_DISPARITY, 0);
  StereoCalibration& c = result.calibration;
  c.format = kStereoCalibrationFormat;
  c.width = size.width;
  c.height = size.height;
  c.fx = P1.at<double>(0, 0);
  c.fy = P1.at<double>(1, 1);
  c.cx = P1.at<double>(0, 2);
  c.cy = P1.at<double>(1, 2);
  // P2 = [fx 0 cx Tx·fx; ...] with Tx = −baseline (the right camera is at +x of the left).
  c.baseline = -P2.at<double>(0, 3) / P2.at<double>(0, 0);
  c.rms_reprojection = result.rms;
  SAKI_THROW_UNLESS(c.baseline > 0,
                    core::Format("calibrate: the right camera came out %.3f m to the LEFT of the "
                                 "left one: are the left and right images swapped?",
                                 -c.baseline));
  StereoCalibration::Raw raw;
  raw.width = size.width;
  raw.height = size.height;
  raw.left_matrix = Flatten(K1);
  raw.right_matrix = Flatten(K2);
  raw.left_distortion = Flatten(D1);
  raw.right_distortion = Flatten(D2);
  raw.left_rectification = Flatten(R1);
  raw.right_rectification = Flatten(R2);
  raw.left_projection = Flatten(P1);
  raw.right_projection = Flatten(P2);
  c.raw = raw;
  return result;
}

void RectifyPair(const StereoCalibration& c, const fs::path& left_in, const fs::path& right_in,
                 const fs::path& left_out, const fs::path& right_out) {
  SAKI_THROW_UNLESS(c.raw.has_value(),
                    "rectify: the calibration has no raw section (it describes cameras that are "
                    "rectified already)");
  const StereoCalibration::Raw& raw = *c.raw;
  const cv::Size raw_size(raw.width, raw.height), size(c.width, c.height);
  for (const auto& [in, out, K, D, R, P] :
       {std::tuple{left_in, left_out, raw.left_matrix, raw.left_distortion, raw.left_rectification,
                   raw.left_projection},
        std::tuple{right_in, right_out, raw.right_matrix, raw.right_distortion,
                   raw.right_rectification, raw.right_projection}}) {
    SAKI_THROW_UNLESS(fs::exists(in), in.string() + " is missing");
    const cv::Mat image = cv::imread(in.string(), cv::IMREAD_COLOR);
    SAKI_THROW_UNLESS(!image.empty(), in.string() + ": not an image OpenCV can read");
    SAKI_THROW_UNLESS(image.size() == raw_size,
                      core::Format("%s is %dx%d, but the calibration's raw cameras are %dx%d",
                                   in.c_str(), image.cols, image.rows, raw.width, raw.height));
    cv::Mat map1, map2, rectified;
    cv::initUndistortRectifyMap(Unflatten(K, 3, 3), Unflatten(D, 1, static_cast<int>(D.size())),
                                Unflatten(R, 3, 3), Unflatten(P, 3, 4), size, CV_32FC1, map1, map2);
    cv::remap(image, rectified, map1, map2, cv::INTER_LINEAR);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    SAKI_THROW_UNLESS(cv::imwrite(out.string(), rectified), out.string() + ": cannot write");
  }
}

}  // namespace saki::perception

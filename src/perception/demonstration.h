#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/json.h"
#include "core/se3.h"

/// The demonstration folder a user brings to `saki recover` (docs/perception.md):
///
///   calibration.json             rectified stereo: image size, pinhole, baseline
///   frames/NNNNNN_left.png       rectified left and right images (any format OpenCV reads,
///   frames/NNNNNN_right.png      PNG by default), NNNNNN the frame index, six digits
///   camera_poses.jsonl           one line per frame: {"frame", "t", "pose"} with pose X_WC of the
///                                left camera (OpenCV convention: x right, y down, z forward)
///   masks/<object_id>/NNNNNN.png tracked masks (non-zero = object) on the left image; a missing
///                                file is a dropped frame
///   hand_masks/NNNNNN.png        optional: the demonstrator's hand, removed from object masks
///   disparity/NNNNNN.pfm         optional: left disparity in pixels (e.g. FoundationStereo),
///                                used instead of the built-in stereo
///
/// No OpenCV here: the loaders check the folder's shape and files; images are read by recovery.
namespace saki::perception {

/// Rectified stereo calibration (`calibration.json`, format "saki.stereo_calibration.v1").
/// Both rectified cameras share the pinhole (fx, fy, cx, cy; pixel centres at integer
/// coordinates, OpenCV's convention); the right camera sits `baseline` metres along the left
/// camera's +x axis, so a point at depth Z has disparity d = fx · baseline / Z (u_left − u_right).
struct StereoCalibration {
  std::string format;
  int width = 0, height = 0;    ///< [px] rectified image size
  double fx = 0, fy = 0;        ///< [px] focal lengths
  double cx = 0, cy = 0;        ///< [px] principal point
  double baseline = 0;          ///< [m]
  double rms_reprojection = 0;  ///< [px] from `saki calibrate`; 0 when the camera is synthetic
  /// From `saki calibrate`: the raw cameras and the rectification, so that `saki rectify` can map
  /// raw frames into the rectified ones. Null for a camera that is rectified by construction.
  struct Raw {
    int width = 0, height = 0;                                ///< [px] raw image size
    Eigen::VectorXd left_matrix, right_matrix;                ///< 3 × 3 row-major intrinsics
    Eigen::VectorXd left_distortion, right_distortion;        ///< OpenCV's (k1, k2, p1, p2, k3)
    Eigen::VectorXd left_rectification, right_rectification;  ///< 3 × 3 row-major R1, R2
    Eigen::VectorXd left_projection, right_projection;        ///< 3 × 4 row-major P1, P2
  };
  std::optional<Raw> raw;

  /// Pixel (u, v) at depth Z [m] in the left camera frame.
  Eigen::Vector3d Unproject(double u, double v, double Z) const {
    return {(u - cx) * Z / fx, (v - cy) * Z / fy, Z};
  }
};

inline constexpr const char* kStereoCalibrationFormat = "saki.stereo_calibration.v1";

/// Reads and checks a calibration (sizes and focal lengths positive, principal point inside the
/// image, baseline positive); throws core::json::FileError naming the file, field and value.
StereoCalibration LoadStereoCalibration(const std::filesystem::path& file);
/// As LoadStereoCalibration, from a parsed document, recording problems in it (does not throw).
StereoCalibration ReadStereoCalibration(const core::json::Document& doc);
void SaveStereoCalibration(const std::filesystem::path& file, const StereoCalibration& c);
std::string StereoCalibrationSchema();

/// One line of camera_poses.jsonl.
struct CameraPose {
  int frame = 0;
  double t = 0;    ///< [s]
  core::SE3 X_WC;  ///< world from the left camera (OpenCV axes)
};

/// Rotation from MuJoCo's / OpenGL's camera axes (x right, y up, looking along −z) to OpenCV's
/// (x right, y down, looking along +z): R_W,cv = R_W,gl · diag(1, −1, −1).
core::SE3 CameraPoseFromOpenGl(const core::SE3& X_W_gl);

void WriteCameraPoses(const std::filesystem::path& file, const std::vector<CameraPose>& poses);
/// Throws saki::Error naming the file and line for a malformed line, a repeated or decreasing
/// frame index or time.
std::vector<CameraPose> ReadCameraPoses(const std::filesystem::path& file);

/// A demonstration folder, checked: every frame has both images and a camera pose.
struct Demonstration {
  std::filesystem::path dir;
  StereoCalibration calibration;
  std::vector<CameraPose> poses;  ///< one per frame, in frame order
  /// The frame indices of the folder, increasing (from the left images).
  std::vector<int> frames;
  /// Object ids with a masks/<id>/ folder.
  std::vector<std::string> mask_ids;
  bool has_hand_masks = false;
  bool has_disparity = false;

  std::filesystem::path Left(int frame) const;
  std::filesystem::path Right(int frame) const;
  std::filesystem::path Mask(const std::string& id, int frame) const;  ///< may not exist
  std::filesystem::path HandMask(int frame) const;                     ///< may not exist
  std::filesystem::path Disparity(int frame) const;                    ///< may not exist
};

/// The frame file name stem: six digits.
std::string FrameStem(int frame);

/// Opens a demonstration folder. Throws saki::Error naming what is missing: the folder,
/// calibration.json, camera_poses.jsonl, a frame's right image or camera pose, masks/.
Demonstration OpenDemonstration(const std::filesystem::path& dir);

/// The class of an entity or object id by SAKI's naming convention: the id without a trailing
/// "_<digits>" ("bin_0" → "bin", "cup" → "cup").
std::string ClassOfId(const std::string& id);

}  // namespace saki::perception

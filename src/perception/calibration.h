#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/demonstration.h"

/// Stereo calibration from chessboard image pairs and rectification of raw frames (`saki
/// calibrate`, `saki rectify`), with OpenCV's calib3d behind a header that does not include it.
namespace saki::perception {

struct ChessboardOptions {
  int columns = 0,
      rows = 0;       ///< inner corners per row and per column (a 10 × 7-square board: 9 × 6)
  double square = 0;  ///< [m] side of one square
};

struct StereoCalibrationResult {
  StereoCalibration calibration;           ///< rectified pinhole, baseline, raw cameras
  std::vector<std::string> used, skipped;  ///< the left image of each pair; skipped: why
  double rms = 0;                          ///< [px] stereo RMS reprojection error
};

/// Calibrates a stereo pair from chessboard images: `left[i]` and `right[i]` show the board at
/// the same moment. Pairs where the board is not found in both images are skipped (and listed);
/// at least 4 must remain. Each camera is calibrated (k1, k2, p1, p2, k3), then the pair
/// (stereoCalibrate with the intrinsics as the start), then rectified (stereoRectify, zero
/// disparity at infinity, alpha 0: only valid pixels). Throws saki::Error naming the file for
/// unreadable images, different image sizes, too few usable pairs, a bad board description.
StereoCalibrationResult CalibrateStereo(const std::vector<std::filesystem::path>& left,
                                        const std::vector<std::filesystem::path>& right,
                                        const ChessboardOptions& board);

/// Maps one raw pair into the rectified images the calibration describes (its `raw` section is
/// required) and writes them (PNG unless the suffix names another format OpenCV writes).
void RectifyPair(const StereoCalibration& calibration, const std::filesystem::path& left_in,
                 const std::filesystem::path& right_in, const std::filesystem::path& left_out,
                 const std::filesystem::path& right_out);

/// The board's inner corners in an image (sub-pixel), row by row; empty when it is not found.
std::vector<Eigen::Vector2d> FindChessboard(const std::filesystem::path& image,
                                            const ChessboardOptions& board);

/// Files matching a shell pattern (glob(3)), sorted; throws when none match.
std::vector<std::filesystem::path> MatchFiles(const std::string& pattern);

}  // namespace saki::perception

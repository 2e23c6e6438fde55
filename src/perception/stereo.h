#pragma once

#include <filesystem>
#include <limits>
#include <vector>

/// Stereo depth: disparity of a rectified pair (built-in OpenCV SGBM, or imported), and the PFM
/// files that carry disparity maps between tools. The header carries no OpenCV.
namespace saki::perception {

/// Left-image disparity in pixels (u_left − u_right); +inf where there is no valid match.
struct DisparityMap {
  int width = 0, height = 0;
  std::vector<float> data;  ///< row-major, top row first

  DisparityMap() = default;
  DisparityMap(int w, int h)
      : width(w), height(h), data(std::size_t(w) * h, std::numeric_limits<float>::infinity()) {}
  float at(int u, int v) const { return data[std::size_t(v) * width + u]; }
  float& at(int u, int v) { return data[std::size_t(v) * width + u]; }
  static bool Valid(float d) { return d > 0 && d < std::numeric_limits<float>::infinity(); }
};

/// Semi-global block matching (OpenCV StereoSGBM, MODE_SGBM_3WAY).
struct StereoOptions {
  int num_disparities = 128;  ///< search range, a positive multiple of 16
  int min_disparity = 0;
  int block_size = 5;   ///< odd, 1–11
  int uniqueness = 10;  ///< [%] margin of the best match over the second
  int threads = 0;      ///< OpenCV threads; 0 leaves OpenCV's default
};

/// Throws saki::Error naming the option and value when `options` is invalid.
void CheckStereoOptions(const StereoOptions& options);

/// Disparity of one rectified pair read from image files (any format OpenCV reads; colour is
/// converted to grey). Throws saki::Error naming the file when an image cannot be read or the two
/// sizes differ.
DisparityMap ComputeDisparity(const std::filesystem::path& left, const std::filesystem::path& right,
                              const StereoOptions& options = {});

/// Writes a single-channel PFM (Middlebury convention: "Pf", little-endian, scale −1, rows
/// bottom to top; invalid pixels +inf). Atomic: a temporary file is renamed into place.
void WritePfm(const std::filesystem::path& file, const DisparityMap& map);
/// Reads a single-channel PFM of either byte order; non-finite or non-positive values read as
/// invalid (+inf). Throws saki::Error naming the file for a bad header or a short file.
DisparityMap ReadPfm(const std::filesystem::path& file);

}  // namespace saki::perception

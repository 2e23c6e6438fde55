#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

namespace saki::sim {

/// A row-major image, top row first; `channels` values per pixel.
template <typename T>
struct Image {
  int width = 0;
  int height = 0;
  int channels = 1;
  std::vector<T> data;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), data(std::size_t(w) * h * c) {}
  T& at(int u, int v, int c = 0) { return data[(std::size_t(v) * width + u) * channels + c]; }
  const T& at(int u, int v, int c = 0) const {
    return data[(std::size_t(v) * width + u) * channels + c];
  }
};

using RgbImage = Image<std::uint8_t>;  ///< 3 channels
using DepthImage = Image<float>;       ///< [m] along the optical axis; 0 where nothing was hit
using SegmentationImage = Image<std::int32_t>;  ///< object id per pixel (see Renderer)

/// Writes an 8-bit RGB PNG. Throws saki::Error naming the file on failure.
void WritePng(const std::filesystem::path& file, const RgbImage& image);
/// Writes an 8-bit grey PNG (masks: 0 background, 255 object).
void WriteMaskPng(const std::filesystem::path& file, const Image<std::uint8_t>& mask);
/// Writes a 16-bit grey PNG of depth in millimetres (0 = no surface; clamped to 65535 mm).
void WriteDepthPng(const std::filesystem::path& file, const DepthImage& depth);
/// Writes a 16-bit grey PNG of segmentation ids (ids must lie in [0, 65535]).
void WriteSegmentationPng(const std::filesystem::path& file, const SegmentationImage& seg);

/// Reads an 8-bit RGB or 16-bit grey PNG written by the functions above (for tests and tools).
/// 16-bit images come back with one channel in `grey16`, 8-bit RGB(A) in `rgb` (alpha dropped).
/// Throws saki::Error naming the file on failure.
struct PngContents {
  RgbImage rgb;
  Image<std::uint16_t> grey16;
};
PngContents ReadPng(const std::filesystem::path& file);

}  // namespace saki::sim

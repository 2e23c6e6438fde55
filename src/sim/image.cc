#include "sim/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "core/error.h"

namespace saki::sim {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void PngError(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  *text = message;
  png_longjmp(png, 1);
}

// Writes rows of `bit_depth` bits per channel; `rows` points at big-endian (PNG order) data.
void WriteRows(const std::filesystem::path& file, int width, int height, int color_type,
               int bit_depth, const std::vector<std::uint8_t>& bytes, std::size_t row_bytes) {
  if (width <= 0 || height <= 0) throw Error(file.string() + ": cannot write an empty image");
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  FilePtr f(std::fopen(file.string().c_str(), "wb"));
  if (!f) throw Error(file.string() + ": cannot open for writing");
  std::string error;
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &error, PngError, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw Error(file.string() + ": libpng could not start");
  }
  std::vector<png_bytep> rows(height);
  for (int v = 0; v < height; ++v) {
    rows[v] = const_cast<png_bytep>(bytes.data() + v * row_bytes);
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw Error(file.string() + ": PNG write failed: " + error);
  }
  png_init_io(png, f.get());
  png_set_compression_level(png, 1);  // fast: recordings write thousands of noisy frames
  png_set_IHDR(png, info, width, height, bit_depth, color_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
}

void WriteGrey16(const std::filesystem::path& file, int width, int height,
                 const std::vector<std::uint16_t>& values) {
  std::vector<std::uint8_t> bytes(values.size() * 2);
  for (std::size_t i = 0; i < values.size(); ++i) {
    bytes[2 * i] = static_cast<std::uint8_t>(values[i] >> 8);
    bytes[2 * i + 1] = static_cast<std::uint8_t>(values[i] & 0xFF);
  }
  WriteRows(file, width, height, PNG_COLOR_TYPE_GRAY, 16, bytes, std::size_t(width) * 2);
}

}  // namespace

void WritePng(const std::filesystem::path& file, const RgbImage& image) {
  SAKI_THROW_UNLESS(
      image.channels == 3 && image.data.size() == std::size_t(image.width) * image.height * 3,
      file.string() + ": WritePng needs a 3-channel image");
  WriteRows(file, image.width, image.height, PNG_COLOR_TYPE_RGB, 8, image.data,
            std::size_t(image.width) * 3);
}

void WriteMaskPng(const std::filesystem::path& file, const Image<std::uint8_t>& mask) {
  SAKI_THROW_UNLESS(mask.channels == 1 && mask.data.size() == std::size_t(mask.width) * mask.height,
                    file.string() + ": WriteMaskPng needs a 1-channel image");
  WriteRows(file, mask.width, mask.height, PNG_COLOR_TYPE_GRAY, 8, mask.data,
            std::size_t(mask.width));
}

void WriteDepthPng(const std::filesystem::path& file, const DepthImage& depth) {
  std::vector<std::uint16_t> mm(depth.data.size());
  for (std::size_t i = 0; i < mm.size(); ++i) {
    const float z = depth.data[i];
    mm[i] = (std::isfinite(z) && z > 0)
                ? static_cast<std::uint16_t>(std::min(65535.0f, std::round(z * 1000.0f)))
                : 0;
  }
  WriteGrey16(file, depth.width, depth.height, mm);
}

void WriteSegmentationPng(const std::filesystem::path& file, const SegmentationImage& seg) {
  std::vector<std::uint16_t> ids(seg.data.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    SAKI_THROW_UNLESS(seg.data[i] >= 0 && seg.data[i] <= 65535,
                      file.string() + ": segmentation id " + std::to_string(seg.data[i]) +
                          " does not fit 16 bits");
    ids[i] = static_cast<std::uint16_t>(seg.data[i]);
  }
  WriteGrey16(file, seg.width, seg.height, ids);
}

PngContents ReadPng(const std::filesystem::path& file) {
  FilePtr f(std::fopen(file.string().c_str(), "rb"));
  if (!f) throw Error(file.string() + ": cannot open for reading");
  std::string error;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &error, PngError, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(file.string() + ": libpng could not start");
  }
  PngContents out;
  std::vector<std::uint8_t> bytes;
  std::vector<png_bytep> rows;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    throw Error(file.string() + ": not a readable PNG: " + error);
  }
  png_init_io(png, f.get());
  png_read_info(png, info);
  const int width = static_cast<int>(png_get_image_width(png, info));
  const int height = static_cast<int>(png_get_image_height(png, info));
  const int depth = png_get_bit_depth(png, info);
  const int type = png_get_color_type(png, info);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_RGB_ALPHA || type == PNG_COLOR_TYPE_GRAY_ALPHA)
    png_set_strip_alpha(png);
  const bool grey16 = type == PNG_COLOR_TYPE_GRAY && depth == 16;
  if (!grey16) {
    if (depth == 16) png_set_strip_16(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  }
  png_read_update_info(png, info);
  const std::size_t row_bytes = png_get_rowbytes(png, info);
  bytes.resize(row_bytes * height);
  rows.resize(height);
  for (int v = 0; v < height; ++v) rows[v] = bytes.data() + v * row_bytes;
  png_read_image(png, rows.data());
  png_destroy_read_struct(&png, &info, nullptr);
  if (grey16) {
    out.grey16 = Image<std::uint16_t>(width, height, 1);
    for (std::size_t i = 0; i < out.grey16.data.size(); ++i) {
      out.grey16.data[i] = static_cast<std::uint16_t>((bytes[2 * i] << 8) | bytes[2 * i + 1]);
    }
  } else {
    out.rgb = RgbImage(width, height, 3);
    std::copy(bytes.begin(), bytes.begin() + out.rgb.data.size(), out.rgb.data.begin());
  }
  return out;
}

}  // namespace saki::sim

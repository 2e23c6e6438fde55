#include "perception/stereo.h"

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/format.h"
#include "perception/stereo_internal.h"

namespace saki::perception {
namespace fs = std::filesystem;
constexpr float kInvalid = std::numeric_limits<float>::infinity();

void CheckStereoOptions(const StereoOptions& o) {
  SAKI_THROW_UNLESS(o.num_disparities > 0 && o.num_disparities % 16 == 0,
                    core::Format("stereo: num_disparities must be a positive multiple of 16 "
                                 "(found %d)",
                                 o.num_disparities));
  SAKI_THROW_UNLESS(o.min_disparity >= 0,
                    core::Format("stereo: min_disparity must be >= 0 (found %d)", o.min_disparity));
  SAKI_THROW_UNLESS(o.block_size >= 1 && o.block_size <= 11 && o.block_size % 2 == 1,
                    core::Format("stereo: block_size must be odd, 1-11 (found %d)", o.block_size));
  SAKI_THROW_UNLESS(o.uniqueness >= 0 && o.uniqueness <= 100,
                    core::Format("stereo: uniqueness must be 0-100 %% (found %d)", o.uniqueness));
  SAKI_THROW_UNLESS(o.threads >= 0,
                    core::Format("stereo: threads must be >= 0 (found %d)", o.threads));
}

namespace internal {

cv::Mat ReadGrey(const fs::path& file) {
  SAKI_THROW_UNLESS(fs::exists(file), file.string() + " is missing");
  cv::Mat image = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  SAKI_THROW_UNLESS(!image.empty(), file.string() + ": not an image OpenCV can read");
  return image;
}

cv::Mat DisparityInRegion(const cv::Mat& left, const cv::Mat& right, const cv::Rect& roi,
                          const StereoOptions& o) {
  CheckStereoOptions(o);
  SAKI_THROW_UNLESS(
      left.size() == right.size() && left.type() == CV_8UC1 && right.type() == CV_8UC1,
      "stereo: the left and right images must be 8-bit grey of one size");
  const cv::Rect image(0, 0, left.cols, left.rows);
  const cv::Rect target = roi & image;
  cv::Mat out(roi.size(), CV_32F, cv::Scalar(kInvalid));
  if (target.empty()) return out;
  // Matching a left pixel at column u needs right columns down to u − max disparity, and SGBM
  // leaves that many columns at the left of its input without a match: widen to the left, and
  // pad by the block's half size on the other sides.
  const int max_d = o.min_disparity + o.num_disparities;
  const int pad = o.block_size / 2 + 1;
  // Columns the search needs left of the image are filled with its first column: SGBM then
  // matches pixels near the left edge too (over the disparities that stay inside the image).
  const int want_x0 = target.x - max_d - pad;
  const int x0 = std::max(0, want_x0), x1 = std::min(image.width, target.br().x + pad);
  const int y0 = std::max(0, target.y - pad), y1 = std::min(image.height, target.br().y + pad);
  const int border = x0 - want_x0;
  const cv::Rect crop(x0, y0, x1 - x0, y1 - y0);
  cv::Mat l, r;
  cv::copyMakeBorder(left(crop), l, 0, 0, border, 0, cv::BORDER_REPLICATE);
  cv::copyMakeBorder(right(crop), r, 0, 0, border, 0, cv::BORDER_REPLICATE);
  // SGBM needs an input taller than its block.
  if (l.rows < o.block_size + 2) {
    const int extra = o.block_size + 2 - l.rows;
    cv::copyMakeBorder(l, l, 0, extra, 0, 0, cv::BORDER_REPLICATE);
    cv::copyMakeBorder(r, r, 0, extra, 0, 0, cv::BORDER_REPLICATE);
  }
  const int P1 = 8 * o.block_size * o.block_size, P2 = 32 * o.block_size * o.block_size;
  cv::Ptr<cv::StereoSGBM> sgbm = cv::StereoSGBM::create(
      o.min_disparity, o.num_disparities, o.block_size, P1, P2,
      /*disp12MaxDiff=*/1, /*preFilterCap=*/63, o.uniqueness,
      /*speckleWindowSize=*/50, /*speckleRange=*/2, cv::StereoSGBM::MODE_SGBM_3WAY);
  if (o.threads > 0) cv::setNumThreads(o.threads);
  cv::Mat fixed;  // CV_16S, disparity · 16
  try {
    sgbm->compute(l, r, fixed);
  } catch (const cv::Exception& e) {
    throw Error(
        core::Format("stereo: OpenCV SGBM failed on a %dx%d region: %s", l.cols, l.rows, e.what()));
  }
  const int invalid_fixed = (o.min_disparity - 1) * 16;
  for (int v = target.y; v < target.br().y; ++v) {
    const std::int16_t* row = fixed.ptr<std::int16_t>(v - y0) + border;
    float* dst = out.ptr<float>(v - roi.y);
    for (int u = target.x; u < target.br().x; ++u) {
      const int value = row[u - x0];
      if (value <= invalid_fixed || value <= 0 || value > 16 * u) continue;  // u − d off-image
      dst[u - roi.x] = static_cast<float>(value) / 16.0f;
    }
  }
  return out;
}

cv::Mat DepthSteps(const cv::Mat& d, double step, int margin) {
  cv::Mat steps = cv::Mat::zeros(d.size(), CV_8U);
  if (step <= 0) return steps;
  const auto Jump = [&](float a, float b) {
    return DisparityMap::Valid(a) && DisparityMap::Valid(b) && std::abs(a - b) > step;
  };
  for (int v = 0; v < d.rows; ++v) {
    const float* row = d.ptr<float>(v);
    const float* below = v + 1 < d.rows ? d.ptr<float>(v + 1) : nullptr;
    std::uint8_t* s = steps.ptr<std::uint8_t>(v);
    std::uint8_t* s_below = below ? steps.ptr<std::uint8_t>(v + 1) : nullptr;
    for (int u = 0; u < d.cols; ++u) {
      if (u + 1 < d.cols && Jump(row[u], row[u + 1])) s[u] = s[u + 1] = 255;
      if (below && Jump(row[u], below[u])) s[u] = s_below[u] = 255;
    }
  }
  if (margin > 0) {
    cv::dilate(
        steps, steps,
        cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * margin + 1, 2 * margin + 1)));
  }
  return steps;
}

}  // namespace internal

DisparityMap ComputeDisparity(const fs::path& left, const fs::path& right,
                              const StereoOptions& options) {
  CheckStereoOptions(options);
  const cv::Mat l = internal::ReadGrey(left), r = internal::ReadGrey(right);
  SAKI_THROW_UNLESS(
      l.size() == r.size(),
      core::Format("%s is %dx%d but %s is %dx%d: a rectified pair has one size",
                   left.string().c_str(), l.cols, l.rows, right.string().c_str(), r.cols, r.rows));
  const cv::Mat d = internal::DisparityInRegion(l, r, cv::Rect(0, 0, l.cols, l.rows), options);
  DisparityMap map(l.cols, l.rows);
  for (int v = 0; v < l.rows; ++v) {
    std::memcpy(&map.data[std::size_t(v) * l.cols], d.ptr<float>(v), sizeof(float) * l.cols);
  }
  return map;
}

void WritePfm(const fs::path& file, const DisparityMap& map) {
  SAKI_THROW_UNLESS(
      map.width > 0 && map.height > 0 && map.data.size() == std::size_t(map.width) * map.height,
      file.string() + ": refusing to write an empty or inconsistent disparity map");
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    SAKI_THROW_UNLESS(out, "cannot write " + tmp.string());
    out << "Pf\n" << map.width << " " << map.height << "\n-1\n";
    std::vector<float> row(map.width);
    for (int v = map.height - 1; v >= 0; --v) {
      for (int u = 0; u < map.width; ++u) {
        const float d = map.at(u, v);
        row[u] = DisparityMap::Valid(d) ? d : kInvalid;
      }
      static_assert(std::endian::native == std::endian::little, "PFM writer assumes little-endian");
      out.write(reinterpret_cast<const char*>(row.data()),
                std::streamsize(sizeof(float)) * map.width);
    }
    out.flush();
    SAKI_THROW_UNLESS(out, "failed writing " + tmp.string());
  }
  fs::rename(tmp, file);
}

DisparityMap ReadPfm(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  SAKI_THROW_UNLESS(in, "cannot read " + file.string());
  std::string magic;
  int width = 0, height = 0;
  double scale = 0;
  in >> magic >> width >> height >> scale;
  SAKI_THROW_UNLESS(in && magic == "Pf",
                    file.string() + ": not a single-channel PFM (expected \"Pf\", found \"" +
                        magic.substr(0, 8) + "\")");
  SAKI_THROW_UNLESS(width > 0 && height > 0 && width <= 100000 && height <= 100000,
                    core::Format("%s: bad PFM size %dx%d", file.string().c_str(), width, height));
  SAKI_THROW_UNLESS(scale != 0 && std::isfinite(scale),
                    file.string() + ": bad PFM scale (must be non-zero)");
  in.get();  // the single whitespace character after the scale
  const bool little = scale < 0;
  DisparityMap map(width, height);
  std::vector<std::uint32_t> row(width);
  for (int v = height - 1; v >= 0; --v) {
    in.read(reinterpret_cast<char*>(row.data()), std::streamsize(sizeof(float)) * width);
    SAKI_THROW_UNLESS(in, core::Format("%s: file ends early (%dx%d floats expected)",
                                       file.string().c_str(), width, height));
    for (int u = 0; u < width; ++u) {
      std::uint32_t bits = row[u];
      if (little != (std::endian::native == std::endian::little)) bits = __builtin_bswap32(bits);
      const float d = std::bit_cast<float>(bits);
      map.at(u, v) = std::isfinite(d) && d > 0 ? d : kInvalid;
    }
  }
  return map;
}

}  // namespace saki::perception

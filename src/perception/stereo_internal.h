#pragma once

// OpenCV-facing helpers shared by the perception sources. Include only from perception/*.cc:
// no header of the module's interface pulls in OpenCV.
#include <filesystem>

#include <opencv2/core.hpp>

#include "perception/stereo.h"

namespace saki::perception::internal {

/// Reads an image as 8-bit grey; throws saki::Error naming the file.
cv::Mat ReadGrey(const std::filesystem::path& file);

/// Disparity [px] (CV_32F, +inf invalid) of `roi` of the left image, matching only the columns
/// the search range needs. `left` and `right` are 8-bit grey of one size.
cv::Mat DisparityInRegion(const cv::Mat& left, const cv::Mat& right, const cv::Rect& roi,
                          const StereoOptions& options);

}  // namespace saki::perception::internal

#pragma once

// OpenCV-facing helpers shared by the perception sources. Include only from perception/*.cc
// (and its tests): no header of the module's interface pulls in OpenCV.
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

/// The pixels (CV_8U, 255) of the disparity map `d` (CV_32F, +inf invalid) within `margin` px of a
/// depth step: two adjacent valid disparities more than `step` px apart. Block matching carries
/// the nearer side's disparity a few pixels across a depth discontinuity. `step` <= 0: none.
cv::Mat DepthSteps(const cv::Mat& d, double step, int margin);

}  // namespace saki::perception::internal

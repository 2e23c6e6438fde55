#include "perception/recover.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <numbers>
#include <numeric>
#include <unordered_map>

#include <Eigen/Eigenvalues>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "core/format.h"
#include "perception/hold_internal.h"
#include "perception/stereo_internal.h"
#include "perception/support_internal.h"

namespace saki::perception {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using Clock = std::chrono::steady_clock;

constexpr double kMovedDistance = 0.01;  // [m] moved from rest: in the hand (as skill/)
constexpr int kMinRestingFrames = 3;     // measured frames to pool for a rest, at least
constexpr double kRobustScale = 0.004;   // [m] Cauchy scale of the shape fit
// A fit's costs in robust units: one is a point a robust scale off the surface.
constexpr double kRobustUnit = 0.5 * kRobustScale * kRobustScale;
constexpr double kInlierDistance = 0.01;  // [m] a point this close to the fitted surface fits
constexpr double kPlateThickness = 0.02;  // [m] a board's thickness (its back is never seen)
// [rad] scale of the previous frame's rotation prior, and its growth per second of gap
constexpr double kPriorTurn = 0.15, kPriorTurnRate = 0.3;
// Besides its best fit, a frame offers this many distinct alternatives to the track-level choice
// (and any fits from turned starts, FitTurned).
constexpr std::size_t kAlternatives = 2;
// A fit with fewer of the points on its surface is not measured.
constexpr double kMinInlierFraction = 0.8;
// A fit whose silhouette covers more than this fraction of background seen behind it is wrong.
constexpr double kMaxContradiction = 0.1;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// --- masks and clouds ---------------------------------------------------------------------------

// A mask as 0/255, or empty when the file does not exist. Throws for an unreadable file or a
// size that differs from the calibration's.
cv::Mat ReadMask(const fs::path& file, const StereoCalibration& c) {
  if (!fs::exists(file)) return {};
  cv::Mat m = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
  SAKI_THROW_UNLESS(!m.empty(), file.string() + ": not an image OpenCV can read");
  SAKI_THROW_UNLESS(m.cols == c.width && m.rows == c.height,
                    core::Format("%s is %dx%d, but calibration.json says %dx%d",
                                 file.string().c_str(), m.cols, m.rows, c.width, c.height));
  cv::Mat binary;
  cv::threshold(m, binary, 0, 255, cv::THRESH_BINARY);
  return binary;
}

cv::Mat Disc(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

// Per-frame depth: the built-in stereo over a region, or the folder's imported disparity.
class DepthSource {
 public:
  DepthSource(const Demonstration& demo, const RecoverOptions& o) : demo_(demo), o_(o) {
    imported_ = o.use_imported_disparity && demo.has_disparity;
  }
  bool imported() const { return imported_; }

  // Disparity over `roi` of frame `frame` (CV_32F, +inf invalid); the built-in stereo searches
  // `range` when given (min, count), else the options' range.
  cv::Mat Disparity(int frame, const cv::Rect& roi, std::optional<std::pair<int, int>> range = {}) {
    const StereoCalibration& c = demo_.calibration;
    if (imported_) {
      if (frame != cached_frame_) {
        const fs::path file = demo_.Disparity(frame);
        SAKI_THROW_UNLESS(fs::exists(file), file.string() +
                                                " is missing (the folder has disparity/, so "
                                                "every frame needs one)");
        cached_ = ReadPfm(file);
        SAKI_THROW_UNLESS(
            cached_.width == c.width && cached_.height == c.height,
            core::Format("%s is %dx%d, but calibration.json says %dx%d", file.string().c_str(),
                         cached_.width, cached_.height, c.width, c.height));
        cached_frame_ = frame;
      }
      cv::Mat out(roi.size(), CV_32F);
      for (int v = 0; v < roi.height; ++v) {
        for (int u = 0; u < roi.width; ++u) out.at<float>(v, u) = cached_.at(roi.x + u, roi.y + v);
      }
      return out;
    }
    if (frame != image_frame_) {
      const auto start = Clock::now();
      Pair pair;
      if (next_.valid() && next_frame_ == frame) {
        pair = next_.get();  // rethrows a reading error
      } else {
        if (next_.valid()) next_.wait();
        pair = ReadPair(frame);
      }
      left_ = std::move(pair.left);
      right_ = std::move(pair.right);
      image_frame_ = frame;
      // Decode the following frame's images on another thread while this one is matched and
      // fitted (decoding two PNGs costs more than the masked stereo and the fit together).
      const auto it = std::upper_bound(demo_.frames.begin(), demo_.frames.end(), frame);
      if (it != demo_.frames.end()) {
        next_frame_ = *it;
        next_ = std::async(std::launch::async, [this, f = *it] { return ReadPair(f); });
      }
      read_seconds_ += Seconds(start);
    }
    StereoOptions stereo = o_.stereo;
    if (range) {
      stereo.min_disparity = range->first;
      stereo.num_disparities = range->second;
    }
    return internal::DisparityInRegion(left_, right_, roi, stereo);
  }

  double read_seconds() const { return read_seconds_; }
  ~DepthSource() {
    if (next_.valid()) next_.wait();
  }

 private:
  struct Pair {
    cv::Mat left, right;
  };
  Pair ReadPair(int frame) const {
    const StereoCalibration& c = demo_.calibration;
    Pair p{internal::ReadGrey(demo_.Left(frame)), internal::ReadGrey(demo_.Right(frame))};
    for (const auto& [image, file] :
         {std::pair{&p.left, demo_.Left(frame)}, std::pair{&p.right, demo_.Right(frame)}}) {
      SAKI_THROW_UNLESS(
          image->cols == c.width && image->rows == c.height,
          core::Format("%s is %dx%d, but calibration.json says %dx%d", file.string().c_str(),
                       image->cols, image->rows, c.width, c.height));
    }
    return p;
  }

  const Demonstration& demo_;
  const RecoverOptions& o_;
  bool imported_ = false;
  std::future<Pair> next_;
  int next_frame_ = -1;
  double read_seconds_ = 0;
  DisparityMap cached_;
  int cached_frame_ = -1, image_frame_ = -1;
  cv::Mat left_, right_;
};

// World points of the mask's pixels inside `roi` that have a valid disparity in `d` (the
// disparity over `roi`) away from its steps (DepthSteps), every `stride`-th pixel along both
// axes.
std::vector<Vector3d> CloudFromDisparity(const cv::Mat& mask, const cv::Mat& d, const cv::Rect& roi,
                                         const core::SE3& X_WC, const StereoCalibration& c,
                                         const RecoverOptions& o, int stride = 1) {
  std::vector<Vector3d> points;
  const double fb = c.fx * c.baseline;
  const cv::Mat steps = internal::DepthSteps(d, o.depth_step, o.depth_step_margin);
  for (int v = 0; v < roi.height; v += stride) {
    const std::uint8_t* m = mask.ptr<std::uint8_t>(roi.y + v) + roi.x;
    const float* dv = d.ptr<float>(v);
    const std::uint8_t* near_step = steps.ptr<std::uint8_t>(v);
    for (int u = 0; u < roi.width; u += stride) {
      if (m[u] == 0 || !DisparityMap::Valid(dv[u]) || near_step[u]) continue;
      points.push_back(X_WC * c.Unproject(roi.x + u, roi.y + v, fb / dv[u]));
    }
  }
  return points;
}

// World points of the mask's pixels that have a valid disparity.
std::vector<Vector3d> Cloud(const cv::Mat& mask, int frame, const core::SE3& X_WC,
                            const StereoCalibration& c, DepthSource& depth, double* seconds,
                            const RecoverOptions& o, int stride = 1) {
  const cv::Rect roi = cv::boundingRect(mask);
  if (roi.empty()) return {};
  const auto start = Clock::now();
  const cv::Mat d = depth.Disparity(frame, roi);
  *seconds += Seconds(start);
  return CloudFromDisparity(mask, d, roi, X_WC, c, o, stride);
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const auto mid = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  const auto k = static_cast<long>(std::clamp(q, 0.0, 1.0) * double(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[static_cast<std::size_t>(k)];
}

// Drops points whose depth from the camera strays more than `extent` from the median depth,
// then points farther than `extent` from the (coordinate-wise) median point.
std::vector<Vector3d> RemoveOutliers(const std::vector<Vector3d>& points, const Vector3d& camera,
                                     double extent) {
  std::vector<double> range(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) range[i] = (points[i] - camera).norm();
  const double r_med = Median(range);
  std::vector<Vector3d> kept;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (std::abs(range[i] - r_med) <= extent) kept.push_back(points[i]);
  }
  Vector3d med;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c(kept.size());
    for (std::size_t i = 0; i < kept.size(); ++i) c[i] = kept[i][a];
    med[a] = Median(c);
  }
  std::vector<Vector3d> out;
  for (const Vector3d& p : kept) {
    if ((p - med).norm() <= extent) out.push_back(p);
  }
  return out;
}

// --- the shape fit ------------------------------------------------------------------------------

// Signed distance from (x, y) to the rectangle centred at (cx, cy) with half sizes (hx, hy).
double Box2(double x, double y, double cx, double cy, double hx, double hy) {
  const double dx = std::abs(x - cx) - hx, dy = std::abs(y - cy) - hy;
  const double ox = std::max(dx, 0.0), oy = std::max(dy, 0.0);
  // hypot is slow, and exact when a side is zero (the usual case: nearest a face, not a corner).
  const double outside = ox == 0 ? oy : oy == 0 ? ox : std::hypot(ox, oy);
  return outside + std::min(std::max(dx, dy), 0.0);
}

// Signed distance from a point in the object frame to the primitive.
double SignedDistance(const ObjectShape& s, const Vector3d& q) {
  if (s.kind == ObjectShape::Kind::kCylinder) {
    // In the (r, z) half-plane the solid is a rectangle (or a wall and a bottom).
    const double r = q.head<2>().norm(), R = s.size[0], h = 0.5 * s.size[1];
    if (s.inner_radius <= 0) return Box2(r, q.z(), 0.5 * R, 0, 0.5 * R, h);
    const double wall =
        Box2(r, q.z(), 0.5 * (R + s.inner_radius), 0, 0.5 * (R - s.inner_radius), h);
    if (s.bottom_thickness <= 0) return wall;
    const double t = s.bottom_thickness;
    return std::min(wall, Box2(r, q.z(), 0.5 * R, -h + 0.5 * t, 0.5 * R, 0.5 * t));
  }
  const Vector3d d = q.cwiseAbs() - 0.5 * s.size;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}

// Whether a point in the object frame lies over a vessel's open top (a cylinder with a bottom:
// inside its inner radius, above its rim), where no surface is. Looking into a cup, block
// matching carries the near rim's depth up over the dark interior for ten rows or more (pouring
// seed 9: a fifth of the cup's points floated up to 12 mm over the opening, and the fit leaned
// 5-10 degrees to lift the near rim onto them), so those points weigh kOpeningWeight. Not for a
// ring open at both ends (a roll of tape; tried over both ends: five of ten recordings read it
// turned over, 19-139 degrees off).
constexpr double kOpeningWeight = 0.1;
bool OverOpening(const ObjectShape& s, const Vector3d& q) {
  if (s.kind != ObjectShape::Kind::kCylinder || s.inner_radius <= 0 || s.bottom_thickness <= 0)
    return false;
  return q.z() > 0.5 * s.size[1] && q.head<2>().norm() < s.inner_radius - 0.001;
}

Matrix3d RotationFromZ(const Vector3d& axis) {
  return Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), axis).toRotationMatrix();
}

Matrix3d Exp(const Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12) return Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
}

struct Pose {
  Vector3d centre = Vector3d::Zero();
  Matrix3d R = Matrix3d::Identity();  // R_WO
};

// What a fitted primitive's silhouette must agree with in one frame. The silhouette is the
// convex hull of the projected outline samples (edges or rims: the primitives are convex); its
// samples must fall on pixels the object may cover — its own mask, the hand's, or something
// nearer (an occluder), or where the camera has no depth — and the visible mask's boundary
// must lie inside it. Both as residuals in metres at the object's distance, beyond a dead zone
// of kOutlineDeadZone px (a tracker's masks are a pixel or two off). Point residuals alone
// cannot tell a box's 5 cm side from its 4 cm side once boundary pixels are eroded, nor which
// way a box mostly hidden under a hand lies; the outline can.
constexpr double kOutlineDeadZone = 1.5;            // [px]
constexpr double kOutlineScale = 2.0;               // [px] Cauchy scale of the outline residuals
constexpr std::size_t kOutlineBoundaryPoints = 48;  // mask boundary points used, at most
// Weight of each outline residual against a point's. Measured on 10 seeded demonstrations of
// each task (bench/perception.sh): 1 leaves the eraser's fits as they were (points decide), 8
// halves its error, 16 brings it to ~5 mm; the cans and cups improve too.
constexpr double kOutlineWeight = 16;
struct Outline {
  const std::vector<Vector3d>* samples = nullptr;  // outline samples, object frame
  core::SE3 X_CW;
  const StereoCalibration* cal = nullptr;
  cv::Rect roi;                       // the region of `to_allowed` (inside the image)
  cv::Mat to_allowed;                 // CV_32F over roi: px to the nearest allowed pixel
  std::vector<cv::Point2f> boundary;  // the visible mask's boundary (image pixels)
  double weight = kOutlineWeight;

  int size() const { return static_cast<int>(samples->size() + boundary.size()); }

  // Distance map at a (sub)pixel of the image, bilinear; outside the region, the border's value
  // plus the distance to it.
  double ToAllowed(double u, double v) const {
    const double x = u - roi.x, y = v - roi.y;
    const double cx = std::clamp(x, 0.0, roi.width - 1.0),
                 cy = std::clamp(y, 0.0, roi.height - 1.0);
    const int x0 = std::min(static_cast<int>(cx), roi.width - 2 < 0 ? 0 : roi.width - 2);
    const int y0 = std::min(static_cast<int>(cy), roi.height - 2 < 0 ? 0 : roi.height - 2);
    const int x1 = std::min(x0 + 1, roi.width - 1), y1 = std::min(y0 + 1, roi.height - 1);
    const double fx = cx - x0, fy = cy - y0;
    const double value =
        (1 - fy) * ((1 - fx) * to_allowed.at<float>(y0, x0) + fx * to_allowed.at<float>(y0, x1)) +
        fy * ((1 - fx) * to_allowed.at<float>(y1, x0) + fx * to_allowed.at<float>(y1, x1));
    // Beyond the image nothing is known: only the distance to the region inside it counts.
    const double iu = std::clamp(u, 0.0, cal->width - 1.0),
                 iv = std::clamp(v, 0.0, cal->height - 1.0);
    const double du = iu - roi.x - cx, dv = iv - roi.y - cy;
    // (Nearly always inside the region: hypot is slow, and exact for a zero side.)
    return value + (du == 0 ? std::abs(dv) : dv == 0 ? std::abs(du) : std::hypot(du, dv));
  }

  // How far [px] an image point lies outside a convex polygon (0 inside or on it): the distance
  // to its nearest edge by the formulas cv::pointPolygonTest uses (measured: the same tracks, bit
  // for bit), but only for points outside — an inside point, the usual case, costs a cross
  // product per edge instead. (The residual ignores how deep inside a point is.)
  static double OutsideConvex(const std::vector<cv::Point2f>& hull, const cv::Point2f& p) {
    const std::size_t n = hull.size();
    if (n < 3) return std::max(0.0, -cv::pointPolygonTest(hull, p, /*measureDist=*/true));
    bool positive = false, negative = false;
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2f& a = hull[i];
      const cv::Point2f& b = hull[(i + 1) % n];
      const double cross =
          (double(b.x) - a.x) * (double(p.y) - a.y) - (double(b.y) - a.y) * (double(p.x) - a.x);
      positive |= cross > 0;
      negative |= cross < 0;
    }
    if (!(positive && negative)) return 0.0;
    double min_num = std::numeric_limits<float>::max(), min_denom = 1;
    cv::Point2f v = hull[n - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2f v0 = v;
      v = hull[i];
      const double dx = v.x - v0.x, dy = v.y - v0.y;
      const double dx1 = p.x - v0.x, dy1 = p.y - v0.y;
      const double dx2 = p.x - v.x, dy2 = p.y - v.y;
      double num, denom = 1;
      if (dx1 * dx + dy1 * dy <= 0) {
        num = dx1 * dx1 + dy1 * dy1;
      } else if (dx2 * dx + dy2 * dy >= 0) {
        num = dx2 * dx2 + dy2 * dy2;
      } else {
        num = dy1 * dx - dx1 * dy;
        num *= num;
        denom = dx * dx + dy * dy;
      }
      if (num * min_denom < min_num * denom) {
        min_num = num;
        min_denom = denom;
        if (min_num == 0) break;
      }
    }
    return std::sqrt(min_num / min_denom);
  }

  // Appends the residuals of the primitive at (R, centre) to r from index `at`.
  void Residuals(const Matrix3d& R, const Vector3d& centre, Eigen::VectorXd* r, long at) const {
    // In the point residuals' unit: kOutlineScale px beyond the dead zone count as one robust
    // scale.
    const double metres_per_px = kRobustScale / kOutlineScale;
    std::vector<cv::Point2f> projected;
    projected.reserve(samples->size());
    for (const Vector3d& s : *samples) {
      const Vector3d q = X_CW * (R * s + centre);
      const double z = std::max(q.z(), 0.05);
      const double u = cal->fx * q.x() / z + cal->cx, v = cal->fy * q.y() / z + cal->cy;
      projected.emplace_back(static_cast<float>(u), static_cast<float>(v));
      (*r)[at++] = metres_per_px * std::max(0.0, ToAllowed(u, v) - kOutlineDeadZone);
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(projected, hull);
    for (const cv::Point2f& b : boundary) {
      (*r)[at++] = metres_per_px * std::max(0.0, OutsideConvex(hull, b) - kOutlineDeadZone);
    }
  }
};

// A static entity the object cannot pass through (internal::Solid; by default a table), fitted
// before the object (SolidOf). A fit whose outline samples (box corners and edges, cylinder
// rims) lie inside it beyond kSolidDeadZone pays kSolidWeight per sample as a point residual of
// the depth. Lying on the table, the eraser's 5 and 4 cm sides look alike to the points and the
// outline; rolled the wrong way its fit sinks ~1 cm into the table.
constexpr double kSolidDeadZone = 0.004;  // [m] the entity's fitted faces are a few mm off
constexpr double kSolidWeight = 16;
using internal::Solid;

struct FitResult {
  Pose pose;
  double cost = 0;
  double data_cost = 0;  // without the rotation prior's share (points and outline only)
  double rms = 0;        // [m] RMS distance of the inliers
  double inlier_fraction = 0;
};

// Robust (Cauchy) Levenberg–Marquardt fit of the primitive to the points. Parameters: centre
// (3) and a rotation perturbation — 2 for a cylinder (its spin is not observable), 3 for a box.
class ShapeFit {
 public:
  ShapeFit(const ObjectShape& shape, const std::vector<Vector3d>& points)
      : shape_(shape), points_(points) {}

  /// A prior on the rotation (the previous frame's): its axis (cylinder) or its columns (box)
  /// are pulled toward `R` so that a turn of `scale` radians costs as much as every point being
  /// one robust scale off the surface. Partial views (a can's top behind a hand) are ambiguous;
  /// the object turns little between frames.
  void SetRotationPrior(const Matrix3d& R, double scale) {
    prior_ = R;
    prior_weight_ = std::sqrt(double(points_.size())) * kRobustScale / scale;
  }

  /// Silhouette residuals (see Outline); `outline` must outlive the fit.
  void SetOutline(const Outline* outline) { outline_ = outline; }

  /// Residuals of `samples` (object frame) inside any of `solids` (see Solid); both must
  /// outlive the fit.
  void SetSolids(const std::vector<Solid>* solids, const std::vector<Vector3d>* samples) {
    solids_ = solids;
    solid_samples_ = samples;
  }

  // The points within kInlierDistance of the primitive at `pose`.
  std::vector<Vector3d> Inliers(const Pose& pose) const {
    std::vector<Vector3d> out;
    const Matrix3d Rt = pose.R.transpose();
    for (const Vector3d& p : points_) {
      if (std::abs(SignedDistance(shape_, Rt * (p - pose.centre))) < kInlierDistance)
        out.push_back(p);
    }
    return out;
  }

  FitResult Run(const Pose& start) const {
    const bool cylinder = shape_.kind == ObjectShape::Kind::kCylinder;
    const int n = cylinder ? 5 : 6;
    Pose base = start;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    double lambda = 1e-3;
    Eigen::VectorXd r;
    Residuals(base, x, &r);
    double cost = RobustCost(r);
    Eigen::MatrixXd J(r.size(), n);
    Eigen::VectorXd xp, rp, r_new;  // buffers, reused
    for (int iteration = 0; iteration < 30; ++iteration) {
      for (int j = 0; j < n; ++j) {
        xp = x;
        const double h = 1e-5;
        xp[j] += h;
        Residuals(base, xp, &rp);
        J.col(j) = (rp - r) / h;
      }
      // IRLS weights of the Cauchy loss.
      Eigen::VectorXd w(r.size());
      for (int i = 0; i < r.size(); ++i)
        w[i] = Weight(i, r.size()) / (1.0 + std::pow(r[i] / kRobustScale, 2));
      const Eigen::MatrixXd JtW = J.transpose() * w.asDiagonal();
      const Eigen::MatrixXd H = JtW * J;
      const Eigen::VectorXd g = JtW * r;
      bool improved = false;
      for (int attempt = 0; attempt < 8 && !improved; ++attempt) {
        Eigen::MatrixXd A = H;
        A.diagonal() += lambda * (H.diagonal().array() + 1e-9).matrix();
        const Eigen::VectorXd step = -A.ldlt().solve(g);
        const Eigen::VectorXd x_new = x + step;
        Residuals(base, x_new, &r_new);
        const double cost_new = RobustCost(r_new);
        if (cost_new < cost) {
          improved = true;
          const bool small = step.norm() < 1e-7 || cost - cost_new < 1e-12 * (1 + cost);
          x = x_new;
          r.swap(r_new);
          cost = cost_new;
          lambda = std::max(lambda / 3, 1e-9);
          if (small) iteration = 1000;
        } else {
          lambda *= 4;
        }
      }
      if (!improved) break;
      // Re-base the rotation so the perturbation stays small. A box's re-based pose is the same
      // bits (base.R · Exp(0) = base.R), so are its residuals; a cylinder's axis is normalised
      // again, which may move its last bits: its residuals are computed anew.
      base = Apply(base, x);
      x.setZero();
      if (cylinder) Residuals(base, x, &r);
    }
    FitResult result;
    result.pose = Apply(base, x);
    result.cost = cost;
    result.data_cost = cost;
    if (prior_) {
      const long first = static_cast<long>(points_.size());
      const long count = shape_.kind == ObjectShape::Kind::kCylinder ? 3 : 9;
      for (long i = first; i < first + count; ++i)
        result.data_cost -= kRobustUnit * std::log1p(std::pow(r[i] / kRobustScale, 2));
    }
    int inliers = 0;
    double sum = 0;
    const long n_points = static_cast<long>(points_.size());
    for (long i = 0; i < n_points; ++i) {
      if (std::abs(r[i]) < kInlierDistance) {
        ++inliers;
        sum += r[i] * r[i];
      }
    }
    result.inlier_fraction = n_points ? double(inliers) / double(n_points) : 0;
    result.rms = inliers ? std::sqrt(sum / inliers) : 1e9;
    return result;
  }

 private:
  Pose Apply(const Pose& base, const Eigen::VectorXd& x) const {
    Pose p;
    p.centre = base.centre + x.head<3>();
    if (shape_.kind == ObjectShape::Kind::kCylinder) {
      const Vector3d a0 = base.R.col(2);
      const Vector3d t1 = base.R.col(0), t2 = base.R.col(1);
      const Vector3d a = (a0 + x[3] * t1 + x[4] * t2).normalized();
      p.R = RotationFromZ(a);
    } else {
      p.R = base.R * Exp(x.segment<3>(3));
    }
    return p;
  }
  void Residuals(const Pose& base, const Eigen::VectorXd& x, Eigen::VectorXd* r) const {
    const Pose p = Apply(base, x);
    const long n = static_cast<long>(points_.size());
    const bool cylinder = shape_.kind == ObjectShape::Kind::kCylinder;
    const long n_prior = prior_ ? (cylinder ? 3 : 9) : 0;
    const long n_outline = outline_ ? outline_->size() : 0;
    r->resize(n + n_prior + n_outline + SolidCount());
    const Matrix3d Rt = p.R.transpose();
    for (long i = 0; i < n; ++i) {
      const Vector3d q = Rt * (points_[std::size_t(i)] - p.centre);
      (*r)[i] = SignedDistance(shape_, q);
      if (OverOpening(shape_, q)) (*r)[i] *= kOpeningWeight;
    }
    if (prior_) {
      if (cylinder) {
        const Vector3d a = p.R.col(2), a0 = prior_->col(2);
        r->segment<3>(n) = prior_weight_ * (a.dot(a0) >= 0 ? Vector3d(a - a0) : Vector3d(a + a0));
      } else {
        for (int c = 0; c < 3; ++c)
          r->segment<3>(n + 3 * c) = prior_weight_ * (p.R.col(c) - prior_->col(c));
      }
    }
    if (outline_) outline_->Residuals(p.R, p.centre, r, n + n_prior);
    long at = n + n_prior + n_outline;
    if (solids_ != nullptr) {
      for (const Vector3d& sample : *solid_samples_) {
        const Vector3d w = p.R * sample + p.centre;
        for (const Solid& solid : *solids_) {
          (*r)[at++] = std::max(0.0, solid.Depth(w) - kSolidDeadZone);
        }
      }
    }
  }
  long SolidCount() const {
    return solids_ != nullptr ? static_cast<long>(solid_samples_->size() * solids_->size()) : 0;
  }
  // Residuals in order: points and the rotation prior (weight 1), the outline's
  // (Outline::weight each), the solids' (kSolidWeight each).
  double Weight(long i, long size) const {
    const long solid_begin = size - SolidCount();
    if (i >= solid_begin) return kSolidWeight;
    return outline_ && i >= solid_begin - outline_->size() ? outline_->weight : 1.0;
  }
  double RobustCost(const Eigen::VectorXd& r) const {
    double c = 0;
    for (int i = 0; i < r.size(); ++i)
      c += Weight(i, r.size()) * std::log1p(std::pow(r[i] / kRobustScale, 2));
    return kRobustUnit * c;
  }

  const ObjectShape& shape_;
  const std::vector<Vector3d>& points_;
  std::optional<Matrix3d> prior_;
  double prior_weight_ = 0;
  const Outline* outline_ = nullptr;
  const std::vector<Solid>* solids_ = nullptr;
  const std::vector<Vector3d>* solid_samples_ = nullptr;
};

Vector3d Centroid(const std::vector<Vector3d>& points) {
  Vector3d c = Vector3d::Zero();
  for (const Vector3d& p : points) c += p;
  return points.empty() ? c : Vector3d(c / double(points.size()));
}

// Principal axes of a cloud: eigenvalues increasing, vectors as columns.
Eigen::SelfAdjointEigenSolver<Matrix3d> PrincipalAxes(const std::vector<Vector3d>& points) {
  const Vector3d c = Centroid(points);
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& p : points) cov += (p - c) * (p - c).transpose();
  cov /= std::max<double>(1, double(points.size()));
  return Eigen::SelfAdjointEigenSolver<Matrix3d>(cov);
}

// The box's rotations that leave its shape unchanged: 180° about each axis.
std::array<Matrix3d, 4> BoxSymmetries() {
  return {Matrix3d::Identity(), Matrix3d(Eigen::Vector3d(1, -1, -1).asDiagonal()),
          Matrix3d(Eigen::Vector3d(-1, 1, -1).asDiagonal()),
          Matrix3d(Eigen::Vector3d(-1, -1, 1).asDiagonal())};
}

double RotationAngle(const Matrix3d& A, const Matrix3d& B) {
  const double c = std::clamp(0.5 * ((A.transpose() * B).trace() - 1), -1.0, 1.0);
  return std::acos(c);
}

// Of the box rotations that look like A (A turned by one of the box's symmetries), the one
// nearest to B.
Matrix3d NearestSymmetric(const Matrix3d& A, const Matrix3d& B) {
  Matrix3d nearest = A;
  for (const Matrix3d& S : BoxSymmetries()) {
    if (RotationAngle(A * S, B) < RotationAngle(nearest, B)) nearest = A * S;
  }
  return nearest;
}

// The angle between two box rotations, up to the box's symmetries.
double SymmetricAngle(const Matrix3d& A, const Matrix3d& B) {
  return RotationAngle(NearestSymmetric(A, B), B);
}

// How far the primitive turns from rotation A to B, as far as its shape shows: a cylinder's
// axis (either sign), a box's rotation up to its half turns.
double Turn(const ObjectShape& s, const Matrix3d& A, const Matrix3d& B) {
  if (s.kind == ObjectShape::Kind::kCylinder)
    return std::acos(std::min(1.0, std::abs(A.col(2).dot(B.col(2)))));
  return SymmetricAngle(A, B);
}

// One frame's accepted fit, for the track-level choice.
struct Candidate {
  Pose pose;
  double cost = 0;  // the fit's data cost (points and outline)
  double hold = 0;  // [robust units] its disagreement with the hand's hold (HoldCost)
  enum class From { kForward, kBackward, kTurned };
  From from = From::kForward;  // the pass that fitted it (FitBackward, FitTurned)
};

// The track-level choice among the frames' candidates: the path through at most one candidate
// per frame that minimises the candidates' costs above their frame's best (in units of the
// robust scale squared) plus, between consecutive chosen frames, the squared jump and turn
// over what a hand does in the time between (kPathJump + kPathSpeed·Δt, kPathTurn +
// kPathTurnRate·Δt), plus kPathSkip for every frame with candidates left out. A wrong fit
// that several frames under a hand agree on costs two implausible jumps, unless no frame
// around it offers anything better. Returns the chosen candidate per frame, or -1.
constexpr double kPathJump = 0.01, kPathSpeed = 0.5;    // [m], [m/s]
constexpr double kPathTurn = 0.1, kPathTurnRate = 2.0;  // [rad], [rad/s]
constexpr double kPathSkip = 20;
constexpr double kPathLookBack = 1.0;  // [s] the longest gap one step of the path spans
std::vector<int> ConsistentPath(const ObjectShape& shape,
                                const std::vector<std::vector<Candidate>>& candidates,
                                const std::vector<double>& t) {
  std::vector<std::size_t> with;  // frames that have candidates
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (!candidates[k].empty()) with.push_back(k);
  }
  auto Unary = [&](std::size_t k, std::size_t c) {
    double lowest = candidates[k][c].cost;
    for (const Candidate& other : candidates[k]) lowest = std::min(lowest, other.cost);
    return (candidates[k][c].cost - lowest) / kRobustUnit + candidates[k][c].hold;
  };
  // total[m][c]: the cheapest path ending at candidate c of frame with[m]; from[m][c] its
  // previous (m', c'), or (-1, -1) when it starts there.
  std::vector<std::vector<double>> total(with.size());
  std::vector<std::vector<std::pair<int, int>>> from(with.size());
  for (std::size_t m = 0; m < with.size(); ++m) {
    const std::size_t k = with[m];
    total[m].assign(candidates[k].size(), 0);
    from[m].assign(candidates[k].size(), {-1, -1});
    for (std::size_t c = 0; c < candidates[k].size(); ++c) {
      double best = kPathSkip * double(m);  // start here
      for (std::size_t q = m; q-- > 0;) {
        const std::size_t j = with[q];
        const double dt = t[k] - t[j];
        // Across a longer gap only from the frame just before it: nothing seen in between
        // argues against the chain (the hand hid the object for a while), and without it the
        // frames on either side of the gap could not both be kept.
        if (dt > kPathLookBack && q + 1 < m) break;
        for (std::size_t b = 0; b < candidates[j].size(); ++b) {
          const Pose& A = candidates[j][b].pose;
          const Pose& B = candidates[k][c].pose;
          const double jump = (B.centre - A.centre).norm() / (kPathJump + kPathSpeed * dt);
          const double turn = Turn(shape, A.R, B.R) / (kPathTurn + kPathTurnRate * dt);
          const double cost =
              total[q][b] + jump * jump + turn * turn + kPathSkip * double(m - q - 1);
          if (cost < best) {
            best = cost;
            from[m][c] = {static_cast<int>(q), static_cast<int>(b)};
          }
        }
      }
      total[m][c] = best + Unary(k, c);
    }
  }
  std::vector<int> chosen(candidates.size(), -1);
  if (with.empty()) return chosen;
  double best = 1e300;
  std::pair<int, int> at{-1, -1};
  for (std::size_t m = 0; m < with.size(); ++m) {
    for (std::size_t c = 0; c < total[m].size(); ++c) {
      const double cost = total[m][c] + kPathSkip * double(with.size() - 1 - m);  // end here
      if (cost < best) {
        best = cost;
        at = {static_cast<int>(m), static_cast<int>(c)};
      }
    }
  }
  while (at.first >= 0) {
    chosen[with[static_cast<std::size_t>(at.first)]] = at.second;
    at = from[static_cast<std::size_t>(at.first)][static_cast<std::size_t>(at.second)];
  }
  return chosen;
}

// --- the hand's hold (docs/perception.md, step 7): a hand that holds an object holds it the
// same way until it lets go, so its points near the object keep their place in the object's
// frame. A fit that agrees with the points it sees of the object but turns the object under the
// hand (the eraser's roll about its long axis, when the hand leaves a 10 x 20 px patch: its 5 and
// 4 cm sides look alike) puts the hand on another side of it. The hold's direction: the mean of
// the hand's points within 12 cm of the object's centre, in the object's frame (HoldDirection),
// measured in the hand's last touches before it lifts the resting object (FindHoldReference).
// Measured on eraser seed 15 (block matching, the reference taken at the true pose): at the
// true poses the direction stays within 7-25 deg of it through the whole hold (the visible part
// of the hand changes with the view), the fits rolled a quarter turn read 45-67 deg.
constexpr int kHoldPointsKept = 400;  // per frame, subsampled
constexpr int kHoldReferenceFrames = 10;
static_assert(internal::kHoldCap < kPathSkip);

}  // namespace

namespace internal {

std::optional<Vector3d> HoldDirection(const Matrix3d& R_WO, const Vector3d& p_WO,
                                      const std::vector<Vector3d>& hand_W) {
  constexpr double kReach = 0.12;  // [m]
  constexpr int kMinPoints = 10;
  Vector3d sum = Vector3d::Zero();
  int count = 0;
  for (const Vector3d& q : hand_W) {
    const Vector3d local = R_WO.transpose() * (q - p_WO);
    if (!local.allFinite() || local.norm() > kReach) continue;
    sum += local;
    ++count;
  }
  if (count < kMinPoints || sum.norm() < 1e-9) return std::nullopt;
  return Vector3d(sum.normalized());
}

double HoldTurn(const Vector3d& direction, const Vector3d& reference) {
  double best = std::numbers::pi;
  for (const Matrix3d& S : BoxSymmetries()) {
    best = std::min(best, std::acos(std::clamp(direction.dot(S * reference), -1.0, 1.0)));
  }
  return best;
}

double HoldCost(double turn) {
  constexpr double kSlack = 0.35, kScale = 0.17;  // [rad]
  const double over = std::max(0.0, turn - kSlack) / kScale;
  return std::min(kHoldCap, over * over);
}

}  // namespace internal

namespace {

using internal::HoldCost;
using internal::HoldTurn;

std::optional<Vector3d> HoldDirection(const Pose& pose, const std::vector<Vector3d>& hand) {
  return internal::HoldDirection(pose.R, pose.centre, hand);
}

// The hold's reference direction from the path `chosen` (ConsistentPath's, one index per frame
// or -1): the object's rest before the hand's first touch (the medoid of its frames' chosen
// rotations, the median of their centres), and the last kHoldReferenceFrames touched frames
// before the lift (a touch seen in the image may be a hand still above the object; the last
// touches before it moves are the grip it is carried with). Without them, the same at the end:
// the rest after the hand's last touch and the touches before it. When the hand came down onto
// the object and lifted it at once (none of those touches has hand points near it), the lift's
// first frames, at the rest's rotation. None when neither rest has kMinRestingFrames chosen
// frames followed by a touched frame with a hold direction (HoldDirection).
// Fills the hold's direction and reference frames.
std::optional<HandHold> FindHoldReference(const std::vector<std::vector<Candidate>>& candidates,
                                          const std::vector<int>& chosen,
                                          const std::vector<bool>& touched,
                                          const std::vector<std::vector<Vector3d>>& hand) {
  const std::size_t n = candidates.size();
  auto pose_of = [&](std::size_t k) -> const Pose& {
    return candidates[k][static_cast<std::size_t>(chosen[k])].pose;
  };
  auto from_rest = [&](bool forward) -> std::optional<HandHold> {
    auto frame = [&](std::size_t i) { return forward ? i : n - 1 - i; };
    std::size_t i = 0;
    std::vector<std::size_t> rest;
    for (; i < n && !touched[frame(i)]; ++i) {
      if (chosen[frame(i)] >= 0) rest.push_back(frame(i));
    }
    if (static_cast<int>(rest.size()) < kMinRestingFrames) return std::nullopt;
    Pose at_rest;
    double least = std::numeric_limits<double>::infinity();
    std::vector<double> xs, ys, zs;
    for (const std::size_t a : rest) {
      double sum = 0;
      for (const std::size_t b : rest) sum += SymmetricAngle(pose_of(a).R, pose_of(b).R);
      if (sum < least) {
        least = sum;
        at_rest.R = pose_of(a).R;
      }
      xs.push_back(pose_of(a).centre.x());
      ys.push_back(pose_of(a).centre.y());
      zs.push_back(pose_of(a).centre.z());
    }
    at_rest.centre = Vector3d(Median(xs), Median(ys), Median(zs));
    // The touched frames until the lift (the first of three chosen frames in a row that moved;
    // a single wrong fit does not end it), skipping frames without an observation.
    auto moved = [&](std::size_t k) {
      return (pose_of(k).centre - at_rest.centre).norm() >= kMovedDistance;
    };
    // The lift's frames: the three that moved, and the chosen touched frames after them, up to
    // kHoldReferenceFrames in all (the fits of an object under the hand that comes down on it
    // may slide along it before it moves: the hand's points near it come later).
    std::vector<std::size_t> still, lifting;
    for (int run = 0; i < n && run < 3; ++i) {
      const std::size_t k = frame(i);
      if (candidates[k].empty() && hand[k].empty()) continue;  // nothing seen
      if (!touched[k]) break;  // the hand let go again before it lifted the object
      if (chosen[k] < 0) continue;
      run = moved(k) ? run + 1 : 0;
      if (run == 0) {
        still.push_back(k);
        lifting.clear();
      } else {
        lifting.push_back(k);
      }
    }
    const bool lift_found = lifting.size() == 3;
    for (; lift_found && i < n && touched[frame(i)] &&
           static_cast<int>(lifting.size()) < kHoldReferenceFrames;
         ++i) {
      if (chosen[frame(i)] >= 0) lifting.push_back(frame(i));
    }
    // The last touches before the lift: the hand holds it then as it will while carrying it.
    // When the hand came down onto it and lifted it at once (its points near the object only
    // once it moved, or in fewer than kMinRestingFrames touches before), the lift's complete
    // them: the object still turned as it rested, where the fit puts it.
    Vector3d sum = Vector3d::Zero();
    int used = 0;
    for (std::size_t m = still.size(); m-- > 0 && used < kHoldReferenceFrames;) {
      if (const std::optional<Vector3d> d = HoldDirection(at_rest, hand[still[m]])) {
        sum += *d;
        ++used;
      }
    }
    for (std::size_t m = 0; m < lifting.size() && used < kMinRestingFrames; ++m) {
      Pose lifted = at_rest;
      lifted.centre = pose_of(lifting[m]).centre;
      if (const std::optional<Vector3d> d = HoldDirection(lifted, hand[lifting[m]])) {
        sum += *d;
        ++used;
      }
    }
    if (used == 0 || sum.norm() < 1e-9) return std::nullopt;
    HandHold hold;
    hold.direction = sum.normalized();
    hold.reference_frames = used;
    return hold;
  };
  if (std::optional<HandHold> r = from_rest(true)) return r;
  return from_rest(false);
}

// Starting poses for a frame with no recent estimate: the visible surface's centroid pushed
// away from the camera, axis up or along the cloud's longest extent.
std::vector<Pose> ColdStarts(const ObjectShape& s, const std::vector<Vector3d>& points,
                             const Vector3d& camera) {
  const Vector3d c = Centroid(points);
  const Vector3d away = (c - camera).normalized();
  const auto axes = PrincipalAxes(points);
  std::vector<Pose> starts;
  if (s.kind == ObjectShape::Kind::kCylinder) {
    for (const Vector3d& axis :
         {Vector3d(Vector3d::UnitZ()), Vector3d(axes.eigenvectors().col(2))}) {
      Pose p;
      p.R = RotationFromZ(axis.z() < 0 ? Vector3d(-axis) : axis);
      p.centre = c + away * 0.5 * s.size[0];
      starts.push_back(p);
    }
  } else {
    // Upright, the longest box side along the cloud's longest horizontal extent.
    Vector3d long_dir = axes.eigenvectors().col(2);
    long_dir.z() = 0;
    if (long_dir.norm() < 1e-6) long_dir = Vector3d::UnitX();
    long_dir.normalize();
    Matrix3d R = Matrix3d::Identity();
    R.col(2) = Vector3d::UnitZ();
    R.col(0) = long_dir;
    R.col(1) = R.col(2).cross(R.col(0));
    Pose p;
    p.R = R;
    p.centre = c + away * 0.5 * s.size.minCoeff();
    starts.push_back(p);
    Pose turned = p;  // the cloud's long extent may be the box's second side
    turned.R = R * Exp(Vector3d(0, 0, 0.5 * M_PI));
    starts.push_back(turned);
    // Lying any way (pressed against a wall, tilted in the hand, half hidden so that the
    // cloud's extents say little): every assignment of the box's sides to the cloud's
    // principal axes (six rotations up to the box's symmetries).
    const Matrix3d E = axes.eigenvectors();
    int order[3] = {0, 1, 2};  // box axes by size, smallest first
    std::sort(order, order + 3, [&](int a, int b) { return s.size[a] < s.size[b]; });
    int cloud_axis[3] = {0, 1, 2};  // cloud_axis[i]: the principal axis box side order[i] lies on
    do {
      Matrix3d Rp;
      for (int i = 0; i < 3; ++i) Rp.col(order[i]) = E.col(cloud_axis[i]);
      if (Rp.determinant() < 0) Rp.col(order[0]) = -Rp.col(order[0]);
      Pose q;
      q.R = Rp;
      q.centre = p.centre;
      starts.push_back(q);
    } while (std::next_permutation(cloud_axis, cloud_axis + 3));
  }
  return starts;
}

// Points spread over the primitive's outer surface, in the object frame (its silhouette).
// A hollow cylinder's pose shifted by its wall thickness toward and away from the camera
// (perpendicular to its axis); none for other shapes.
std::vector<Pose> WallShifted(const ObjectShape& s, const Pose& p, const Vector3d& camera) {
  if (s.kind != ObjectShape::Kind::kCylinder || s.inner_radius <= 0) return {};
  const Vector3d axis = p.R.col(2);
  Vector3d toward = camera - p.centre;
  toward -= toward.dot(axis) * axis;
  if (toward.norm() < 1e-6) return {};
  const Vector3d shift = (s.size[0] - s.inner_radius) * toward.normalized();
  Pose nearer = p, farther = p;
  nearer.centre += shift;
  farther.centre -= shift;
  return {nearer, farther};
}

std::vector<Vector3d> SurfaceSamples(const ObjectShape& s) {
  std::vector<Vector3d> out;
  if (s.kind == ObjectShape::Kind::kCylinder) {
    const double R = s.size[0], h = 0.5 * s.size[1];
    for (int a = 0; a < 24; ++a) {
      const double angle = 2 * M_PI * a / 24;
      const Vector3d dir(std::cos(angle), std::sin(angle), 0);
      for (int z = 0; z <= 6; ++z) out.push_back(R * dir + Vector3d(0, 0, -h + 2 * h * z / 6));
      for (double f : {0.35, 0.7}) {
        out.push_back(f * R * dir + Vector3d(0, 0, h));
        out.push_back(f * R * dir - Vector3d(0, 0, h));
      }
    }
  } else {
    const Vector3d half = 0.5 * s.size;
    for (int axis = 0; axis < 3; ++axis) {
      for (double side : {-1.0, 1.0}) {
        for (int i = 0; i <= 5; ++i) {
          for (int j = 0; j <= 5; ++j) {
            Vector3d p;
            p[axis] = side * half[axis];
            p[(axis + 1) % 3] = half[(axis + 1) % 3] * (-1 + 2.0 * i / 5);
            p[(axis + 2) % 3] = half[(axis + 2) % 3] * (-1 + 2.0 * j / 5);
            out.push_back(p);
          }
        }
      }
    }
  }
  return out;
}

// The primitive's outline in the object frame: a box's corners and points along its edges, a
// cylinder's two rims. Any view's silhouette is the convex hull of their projections.
std::vector<Vector3d> OutlineSamples(const ObjectShape& s) {
  std::vector<Vector3d> out;
  if (s.kind == ObjectShape::Kind::kCylinder) {
    const double R = s.size[0], h = 0.5 * s.size[1];
    for (int a = 0; a < 24; ++a) {
      const double angle = 2 * M_PI * a / 24;
      for (double z : {-h, h}) out.emplace_back(R * std::cos(angle), R * std::sin(angle), z);
    }
    return out;
  }
  const Vector3d half = 0.5 * s.size;
  for (int axis = 0; axis < 3; ++axis) {  // the 12 edges, 5 points each (corners shared)
    for (double a : {-1.0, 1.0}) {
      for (double b : {-1.0, 1.0}) {
        for (int i = 0; i <= 4; ++i) {
          if (axis > 0 && (i == 0 || i == 4)) continue;  // corners once
          Vector3d p;
          p[axis] = half[axis] * (-1 + 2.0 * i / 4);
          p[(axis + 1) % 3] = a * half[(axis + 1) % 3];
          p[(axis + 2) % 3] = b * half[(axis + 2) % 3];
          out.push_back(p);
        }
      }
    }
  }
  return out;
}

// What the camera saw around the object in one frame: for checking a fit's silhouette.
struct View {
  const cv::Mat* mask = nullptr;  // the object's raw mask (before hand removal and erosion)
  const cv::Mat* hand = nullptr;  // the hand's mask, or empty
  cv::Mat disparity;              // over `roi`
  cv::Rect roi;
  core::SE3 X_CW;
  // Over `roi`: the object's and the hand's masks grown by kMaskError (ComputeNearMasks).
  cv::Mat near_masks;
};

// [px] How far a tracker's mask boundary may lie from the true silhouette (record-demo's: shrunk
// by 1 px or grown by 1-2 px), plus half a pixel for rounding a projected sample.
constexpr int kMaskError = 2;

void ComputeNearMasks(View* view) {
  cv::Mat m = (*view->mask)(view->roi).clone();
  if (!view->hand->empty()) m |= (*view->hand)(view->roi);
  cv::dilate(m, view->near_masks, Disc(kMaskError));
}

// The fraction of the fitted primitive's silhouette (its surface samples projected into the
// image, within the region with depth) where the camera sees something more than 3 cm BEHIND
// the hypothesised surface, farther than kMaskError from the object's and the hand's masks: the
// shape cannot be there, or the background would be hidden. (Nearer things are occluders: fine.)
// The margin matters with accurate depth: block matching smears the object's disparity a pixel
// or two over the background beside it, exact disparity does not, and a mask shrunk by a pixel
// then put a lying eraser's fits at 10-13 % (record-demo --true-disparity, wiping seed 3).
double SilhouetteContradiction(const std::vector<Vector3d>& samples, const Pose& pose,
                               const View& view, const StereoCalibration& c) {
  int inside = 0, contradicted = 0;
  const double fb = c.fx * c.baseline;
  for (const Vector3d& s : samples) {
    const Vector3d q = view.X_CW * (pose.R * s + pose.centre);
    if (q.z() <= 0.05) continue;
    const int u = static_cast<int>(std::lround(c.fx * q.x() / q.z() + c.cx));
    const int v = static_cast<int>(std::lround(c.fy * q.y() / q.z() + c.cy));
    if (!view.roi.contains(cv::Point(u, v))) continue;
    ++inside;
    if (view.near_masks.at<std::uint8_t>(v - view.roi.y, u - view.roi.x) != 0) continue;
    const float d = view.disparity.at<float>(v - view.roi.y, u - view.roi.x);
    if (!DisparityMap::Valid(d)) continue;
    if (fb / d > q.z() + 0.03) ++contradicted;
  }
  return inside ? double(contradicted) / inside : 0.0;
}

// The outline terms of one frame, over the region with depth: `raw_mask` is the object's mask as
// read, `hand` the hand's (or empty), `points` the object's cloud (world).
Outline MakeOutline(const std::vector<Vector3d>& samples, const View& view, const cv::Mat& raw_mask,
                    const cv::Mat& hand, const std::vector<Vector3d>& points,
                    const StereoCalibration& cal) {
  Outline outline;
  outline.samples = &samples;
  outline.X_CW = view.X_CW;
  outline.cal = &cal;
  outline.roi = view.roi;
  // Allowed: the object's and the hand's masks, pixels without depth, and whatever is nearer
  // than the object's nearest points (occluders).
  std::vector<double> ranges;
  for (const Vector3d& p : points) ranges.push_back((view.X_CW * p).z());
  const double occluder = Percentile(ranges, 0.05) - 0.03;
  const double fb = cal.fx * cal.baseline;
  cv::Mat allowed = raw_mask(view.roi).clone();
  if (!hand.empty()) allowed |= hand(view.roi);
  for (int v = 0; v < view.roi.height; ++v) {
    const float* d = view.disparity.ptr<float>(v);
    std::uint8_t* a = allowed.ptr<std::uint8_t>(v);
    for (int u = 0; u < view.roi.width; ++u) {
      if (!DisparityMap::Valid(d[u]) || fb / d[u] < occluder) a[u] = 255;
    }
  }
  const cv::Mat outside = allowed == 0;
  cv::distanceTransform(outside, outline.to_allowed, cv::DIST_L2, 3);
  // The boundary of what is seen of the object (its mask without the hand's pixels).
  cv::Mat visible = raw_mask(view.roi).clone();
  if (!hand.empty()) visible.setTo(0, hand(view.roi));
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(visible, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE, view.roi.tl());
  std::size_t total = 0;
  for (const auto& c : contours) total += c.size();
  const std::size_t stride = std::max<std::size_t>(1, total / kOutlineBoundaryPoints);
  std::size_t i = 0;
  for (const auto& c : contours) {
    for (const cv::Point& b : c) {
      if (i++ % stride == 0) outline.boundary.emplace_back(float(b.x), float(b.y));
    }
  }
  return outline;
}

// Pixels the object's outline can cover, unoccluded, seen from `camera` at its distance.
double ExpectedPixels(const ObjectShape& s, const Vector3d& centre, const Vector3d& camera,
                      const StereoCalibration& cal) {
  const double distance = (camera - centre).norm();
  // The largest silhouette over all orientations, so a wrong fit cannot shrink the bar:
  // |(side, cap)| for a cylinder, |(face areas)| for a box.
  double area;
  if (s.kind == ObjectShape::Kind::kCylinder) {
    area = std::hypot(2 * s.size[0] * s.size[1], M_PI * s.size[0] * s.size[0]);
  } else {
    area = Vector3d(s.size[1] * s.size[2], s.size[0] * s.size[2], s.size[0] * s.size[1]).norm();
  }
  return std::max(1.0, area * cal.fx * cal.fy / (distance * distance));
}

std::vector<Vector3d> Subsample(const std::vector<Vector3d>& points, int max_points) {
  if (static_cast<int>(points.size()) <= max_points) return points;
  std::vector<Vector3d> out;
  out.reserve(max_points);
  const double stride = double(points.size()) / max_points;
  for (int i = 0; i < max_points; ++i) out.push_back(points[std::size_t(i * stride)]);
  return out;
}

// --- entities -----------------------------------------------------------------------------------

// The points of the largest 26-connected set of occupied voxels (stray stereo matches float
// apart from the entity's surface).
std::vector<Vector3d> LargestCluster(const std::vector<Vector3d>& points, double voxel) {
  auto key = [voxel](const Vector3d& p) {
    const Eigen::Array3i c = (p / voxel).array().floor().cast<int>();
    return (std::int64_t(c.x() & 0x1FFFFF) << 42) | (std::int64_t(c.y() & 0x1FFFFF) << 21) |
           std::int64_t(c.z() & 0x1FFFFF);
  };
  std::unordered_map<std::int64_t, int> cell;  // voxel → component (−1: unvisited)
  for (const Vector3d& p : points) cell.emplace(key(p), -1);
  int components = 0, best = -1;
  std::size_t best_size = 0;
  std::vector<std::int64_t> stack;
  for (auto& [k, label] : cell) {
    if (label >= 0) continue;
    std::size_t size = 0;
    label = components;
    stack.assign(1, k);
    while (!stack.empty()) {
      const std::int64_t c = stack.back();
      stack.pop_back();
      ++size;
      const int x = int((c >> 42) & 0x1FFFFF), y = int((c >> 21) & 0x1FFFFF), z = int(c & 0x1FFFFF);
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            const std::int64_t n = (std::int64_t((x + dx) & 0x1FFFFF) << 42) |
                                   (std::int64_t((y + dy) & 0x1FFFFF) << 21) |
                                   std::int64_t((z + dz) & 0x1FFFFF);
            const auto it = cell.find(n);
            if (it != cell.end() && it->second < 0) {
              it->second = components;
              stack.push_back(n);
            }
          }
        }
      }
    }
    if (size > best_size) {
      best_size = size;
      best = components;
    }
    ++components;
  }
  std::vector<Vector3d> out;
  for (const Vector3d& p : points) {
    if (cell.at(key(p)) == best) out.push_back(p);
  }
  return out;
}

TrackEntity FitEntity(const std::string& id, const std::vector<Vector3d>& all_points,
                      const Vector3d& camera) {
  const std::vector<Vector3d> pooled = LargestCluster(all_points, 0.03);
  // Trim the 2 % tails of each coordinate (stray matches at the mask's edges).
  std::vector<double> xs, ys, zs;
  for (const Vector3d& p : pooled) {
    xs.push_back(p.x());
    ys.push_back(p.y());
    zs.push_back(p.z());
  }
  const Vector3d lo(Percentile(xs, 0.02), Percentile(ys, 0.02), Percentile(zs, 0.02));
  const Vector3d hi(Percentile(xs, 0.98), Percentile(ys, 0.98), Percentile(zs, 0.98));
  std::vector<Vector3d> points;
  for (const Vector3d& p : pooled) {
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) points.push_back(p);
  }
  SAKI_THROW_UNLESS(points.size() >= 50,
                    core::Format("entity %s: only %zu points with depth in its masks", id.c_str(),
                                 points.size()));
  TrackEntity e;
  e.id = id;
  e.class_name = ClassOfId(id);
  const auto axes = PrincipalAxes(points);
  const Vector3d normal = axes.eigenvectors().col(0);
  const double thinness = std::sqrt(std::max(0.0, axes.eigenvalues()[0]));
  if (thinness < 0.01 && std::abs(normal.z()) < 0.3) {
    // A vertical plate: z toward the camera, y up in its plane.
    Vector3d z = normal;
    const Vector3d c = Centroid(points);
    if (z.dot(camera - c) < 0) z = -z;
    const Vector3d y = (Vector3d::UnitZ() - Vector3d::UnitZ().dot(z) * z).normalized();
    const Vector3d x = y.cross(z);
    std::vector<double> us, vs, ws;
    for (const Vector3d& p : points) {
      us.push_back((p - c).dot(x));
      vs.push_back((p - c).dot(y));
      ws.push_back((p - c).dot(z));
    }
    const double u0 = Percentile(us, 0.01), u1 = Percentile(us, 0.99);
    const double v0 = Percentile(vs, 0.01), v1 = Percentile(vs, 0.99);
    const double face = Median(ws);
    Matrix3d R;
    R << x, y, z;
    const Vector3d centre =
        c + x * 0.5 * (u0 + u1) + y * 0.5 * (v0 + v1) + z * (face - 0.5 * kPlateThickness);
    e.pose = core::SE3(core::SO3::FromMatrix(R), centre);
    e.size = Vector3d(u1 - u0, v1 - v0, kPlateThickness);
    return e;
  }
  // An upright box: the footprint's minimum-area rectangle, from the support to the top.
  std::vector<cv::Point2f> xy;
  for (const Vector3d& p : points) xy.emplace_back(float(p.x()), float(p.y()));
  const cv::RotatedRect rect = cv::minAreaRect(xy);
  double yaw = rect.angle * M_PI / 180.0;
  double sx = rect.size.width, sy = rect.size.height;
  while (yaw > M_PI / 4) {
    yaw -= M_PI / 2;
    std::swap(sx, sy);
  }
  while (yaw <= -M_PI / 4) {
    yaw += M_PI / 2;
    std::swap(sx, sy);
  }
  double bottom = hi.z() > 0 ? lo.z() : 0;
  const double top = hi.z();
  if (bottom < 0.03) bottom = 0;  // stands on the floor
  e.pose =
      core::SE3(core::SO3::FromMatrix(Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix()),
                Vector3d(rect.center.x, rect.center.y, 0.5 * (top + bottom)));
  e.size = Vector3d(sx, sy, std::max(top - bottom, 0.005));
  return e;
}

// A plate (a board on a wall, fitted with its z axis toward the camera), not an upright box.
bool IsPlate(const TrackEntity& e) { return std::abs(e.pose.rotation().matrix()(2, 2)) < 0.99; }

// Whether a world point lies over the entity's footprint (inside its box's x and y extents).
bool OverFootprint(const TrackEntity& e, const Vector3d& p_W) {
  const Vector3d q = e.pose.Inverse() * p_W;
  return std::abs(q.x()) <= 0.5 * e.size.x() && std::abs(q.y()) <= 0.5 * e.size.y();
}

// Of a box's face normals (the signed columns of R), the one most along `dir`; its column in
// *axis.
Vector3d FaceToward(const Matrix3d& R, const Vector3d& dir, int* axis = nullptr) {
  Vector3d face = R.col(0);
  int best = 0;
  for (int c = 0; c < 3; ++c) {
    for (const double sign : {1.0, -1.0}) {
      if ((sign * R.col(c)).dot(dir) > face.dot(dir)) {
        face = sign * R.col(c);
        best = c;
      }
    }
  }
  if (axis) *axis = best;
  return face;
}

// The solid an entity is to the object. An upright box (a table) is solid from its top surface
// down to the floor: its fitted box spans only what the camera saw (often the top alone), and
// its top (the 98th percentile of its points' heights, which the entity keeps) lies a few mm
// above the surface; here the top is the median height of the points within 2 cm below it. A
// plate (a board) is its fitted box.
Solid SolidOf(const TrackEntity& e, const std::vector<Vector3d>& points) {
  if (IsPlate(e)) return {e.pose.Inverse(), 0.5 * e.size, e.id, std::nullopt};
  const double top = e.pose.translation().z() + 0.5 * e.size.z();
  std::vector<double> heights;
  for (const Vector3d& p : points) {
    if (OverFootprint(e, p) && p.z() >= top - 0.02 && p.z() <= top) {
      heights.push_back(p.z());
    }
  }
  const double surface = heights.empty() ? top : Median(heights);
  Vector3d centre = e.pose.translation();
  centre.z() = 0.5 * surface;
  return {core::SE3(e.pose.rotation(), centre).Inverse(),
          Vector3d(0.5 * e.size.x(), 0.5 * e.size.y(), 0.5 * std::max(surface, 0.0)), e.id,
          surface};
}

// --- resting contact --------------------------------------------------------------------------

// A resting object whose pose (the object turned onto its nearest face) puts its lowest outline
// sample within kSupportGap of a solid's horizontal top stands on it.
constexpr double kSupportGap = 0.02;  // [m]
// A box whose nearest face down is tilted more than this, or a cylinder neither this near
// upright nor this near lying, leans on something: it is not set on a support.
constexpr double kRestingTilt = 0.5;  // [rad]

// The rotation nearest to R in which the object rests on a horizontal surface: a box on the
// face whose normal points most downward, a cylinder upright (either end down) or on its side;
// none when that turns it by more than `max_tilt` (below π/4).
std::optional<Matrix3d> RestingRotation(const ObjectShape& s, const Matrix3d& R,
                                        double max_tilt = kRestingTilt) {
  auto Turned = [&](const Vector3d& from, const Vector3d& to) -> Matrix3d {
    return Eigen::Quaterniond::FromTwoVectors(from, to).toRotationMatrix() * R;
  };
  const Vector3d down = -Vector3d::UnitZ();
  if (s.kind == ObjectShape::Kind::kBox) {
    const Vector3d face = FaceToward(R, down);
    if (std::acos(std::min(1.0, face.dot(down))) > max_tilt) return std::nullopt;
    return Turned(face, down);
  }
  const Vector3d a = R.col(2);
  const double tilt = std::acos(std::min(1.0, std::abs(a.z())));
  if (tilt <= max_tilt) return Turned(a, a.z() >= 0 ? Vector3d(-down) : down);
  if (M_PI / 2 - tilt <= max_tilt) {
    return Turned(a, Vector3d(a.x(), a.y(), 0).normalized());
  }
  return std::nullopt;
}

// The solid whose horizontal top lies within `gap` of `lowest` (the object's lowest point, at
// `centre`) under the object's centre; none when there is no such top, or when the centre lies
// over the footprint of an entity that is neither solid nor a plate (a basket or tray on the
// table: the object is in it, on its floor).
const Solid* SupportUnder(const Vector3d& centre, double lowest, double gap,
                          const std::vector<Solid>& solids,
                          const std::vector<TrackEntity>& entities) {
  for (const TrackEntity& e : entities) {
    const bool solid =
        std::any_of(solids.begin(), solids.end(), [&](const Solid& s) { return s.id == e.id; });
    if (!solid && !IsPlate(e) && OverFootprint(e, centre)) return nullptr;
  }
  for (const Solid& solid : solids) {
    if (!solid.top || std::abs(lowest - *solid.top) > gap) continue;
    const Vector3d q = solid.X_EW * centre;
    if (std::abs(q.x()) > solid.half.x() || std::abs(q.y()) > solid.half.y()) continue;
    return &solid;
  }
  return nullptr;
}

struct RestingFit {
  Pose pose;
  std::string support;  // the solid it stands on; empty: none
};

// One pose for the frames in which the object rests: the median of their fitted positions and
// the mean of their rotations (a cylinder's axes sign-aligned, a box's rotations turned by the
// symmetry nearest to the middle frame's); then, when it lies on a solid's horizontal top, and
// not inside the footprint of another (upright) entity — a basket or tray on the table: its
// floor is the support — set on that top, turned onto its nearest face, its lowest outline
// sample on the top.
RestingFit FitResting(const ObjectShape& shape, const std::vector<Pose>& poses,
                      const std::vector<Solid>& solids, const std::vector<TrackEntity>& entities,
                      const std::vector<Vector3d>& outline_samples) {
  std::vector<double> xs, ys, zs;
  for (const Pose& p : poses) {
    xs.push_back(p.centre.x());
    ys.push_back(p.centre.y());
    zs.push_back(p.centre.z());
  }
  RestingFit out;
  out.pose.centre = Vector3d(Median(xs), Median(ys), Median(zs));
  const Matrix3d& middle = poses[poses.size() / 2].R;
  if (shape.kind == ObjectShape::Kind::kCylinder) {
    Vector3d axis = Vector3d::Zero();
    for (const Pose& p : poses) {
      axis += p.R.col(2).dot(middle.col(2)) < 0 ? Vector3d(-p.R.col(2)) : Vector3d(p.R.col(2));
    }
    out.pose.R = RotationFromZ(axis.normalized());
  } else {
    const Eigen::Quaterniond q0(middle);
    Eigen::Vector4d sum = Eigen::Vector4d::Zero();
    for (const Pose& p : poses) {
      Eigen::Quaterniond q(NearestSymmetric(p.R, middle));
      if (q.coeffs().dot(q0.coeffs()) < 0) q.coeffs() = -q.coeffs();
      sum += q.coeffs();
    }
    out.pose.R = Eigen::Quaterniond(sum.normalized()).toRotationMatrix();
  }
  const std::optional<Matrix3d> R = RestingRotation(shape, out.pose.R);
  if (!R) return out;
  double lowest = std::numeric_limits<double>::infinity();
  for (const Vector3d& sample : outline_samples) {
    lowest = std::min(lowest, (*R * sample + out.pose.centre).z());
  }
  if (const Solid* support = SupportUnder(out.pose.centre, lowest, kSupportGap, solids, entities)) {
    out.pose.centre.z() += *support->top - lowest;
    out.pose.R = *R;
    out.support = support->id;
  }
  return out;
}

// A box whose face turned most toward a plate (a board on a wall) lies within kFlushGap of the
// plate's surface and within kFlushTilt of parallel to it is pressed on it: it is turned flush
// and its face set on the surface (its centre moves along the plate's normal only).
constexpr double kFlushGap = 0.01;   // [m]
constexpr double kFlushTilt = 0.35;  // [rad]

std::optional<Pose> FlushOnPlate(const ObjectShape& s, const Pose& p,
                                 const std::vector<TrackEntity>& entities) {
  if (s.kind != ObjectShape::Kind::kBox) return std::nullopt;
  for (const TrackEntity& e : entities) {
    if (!IsPlate(e) || !OverFootprint(e, p.centre)) continue;
    const Vector3d n = e.pose.rotation().matrix().col(2);  // the plate's face, toward the camera
    const Vector3d surface = e.pose * Vector3d(0, 0, 0.5 * e.size.z());
    int axis = 0;
    Vector3d f = FaceToward(p.R, -n, &axis);
    if (std::acos(std::min(1.0, -f.dot(n))) > kFlushTilt) continue;
    const double half = 0.5 * s.size[axis];
    const Vector3d face = p.centre + half * f;
    if (std::abs(n.dot(face - surface)) > kFlushGap) continue;
    // Pressed with another face than its contact face: the fit rolled the box (under the hand a
    // box's similar sides look alike); the contact face is what touches the plate.
    double contact_half = half;
    if (s.contact_normal) {
      // Up to the box's half turns: its contact face and the opposite one look alike.
      Vector3d c = p.R * s.contact_normal->normalized();
      if (c.dot(n) > 0) c = -c;
      if (c.dot(f) < std::cos(M_PI / 4)) {
        f = c;
        contact_half = 0.5 * std::abs(s.contact_normal->normalized().dot(s.size));
      }
    }
    Pose flush;
    flush.R = Eigen::Quaterniond::FromTwoVectors(f, -n).toRotationMatrix() * p.R;
    flush.centre = face - n * n.dot(face - surface) + contact_half * n;
    return flush;
  }
  return std::nullopt;
}

}  // namespace

namespace internal {

// RestingRotation tells upright from lying by the tilt limit.
static_assert(kLevelTilt < std::numbers::pi / 4 && kRestingTilt < std::numbers::pi / 4);

std::optional<Matrix3d> LevelOnSupport(const ObjectShape& s, const Matrix3d& R, const Vector3d& p,
                                       const std::vector<Solid>& solids,
                                       const std::vector<TrackEntity>& entities) {
  const std::optional<Matrix3d> level = RestingRotation(s, R, kLevelTilt);
  if (!level) return std::nullopt;
  // How far the level object reaches below its centre (its support function along -z).
  const Vector3d z = level->row(2).transpose();  // the world's z in the object frame
  const double below = s.kind == ObjectShape::Kind::kBox
                           ? 0.5 * s.size.dot(z.cwiseAbs())
                           : 0.5 * s.size.y() * std::abs(z.z()) + s.size.x() * z.head<2>().norm();
  if (SupportUnder(p, p.z() - below, kLevelGap, solids, entities) == nullptr) return std::nullopt;
  return level;
}

LevelledOnSupport LevelOnSupports(const ObjectShape& shape, const std::vector<Solid>& solids,
                                  const std::vector<TrackEntity>& entities,
                                  std::vector<TrackFrame>& frames) {
  LevelledOnSupport out;
  std::vector<double> turns;
  for (TrackFrame& f : frames) {
    const bool box = shape.kind == ObjectShape::Kind::kBox;
    if (!f.measured || (box ? !f.orientation : !f.axis)) continue;
    const Matrix3d R = box ? f.orientation->toRotationMatrix() : RotationFromZ(*f.axis);
    const std::optional<Matrix3d> level = LevelOnSupport(shape, R, f.position, solids, entities);
    if (!level) continue;
    const double turn = Eigen::AngleAxisd(R.transpose() * *level).angle();
    if (turn < 1e-6) continue;  // level already (at rest on it: step 9's resting contact)
    turns.push_back(turn);
    if (box) {
      f.orientation = Eigen::Quaterniond(*level).normalized();
    } else {
      f.axis = level->col(2);
    }
  }
  out.frames = static_cast<int>(turns.size());
  if (!turns.empty()) {
    out.max_turn = *std::max_element(turns.begin(), turns.end());
    out.median_turn = Median(turns);
  }
  return out;
}

}  // namespace internal

namespace {

// --- one frame's evidence, and the fits to it

// What a frame's fits are measured and checked against, kept for the backward pass: the points
// (subsampled for the fit), the outline's terms, the depth around the mask and its near masks
// (the masks themselves are not kept: view.mask and view.hand are null once stored).
struct FrameEvidence {
  std::size_t k = 0;  // index in the demonstration's frames
  double t = 0;
  std::vector<Vector3d> fit_points;
  int points = 0;  // with depth, before subsampling
  Vector3d camera = Vector3d::Zero();
  View view;
  Outline outline;

  // [bytes] what it holds, nearly
  double Bytes() const {
    return double(view.disparity.total() * view.disparity.elemSize() +
                  view.near_masks.total() * view.near_masks.elemSize() +
                  outline.to_allowed.total() * outline.to_allowed.elemSize() +
                  fit_points.size() * sizeof(Vector3d) +
                  outline.boundary.size() * sizeof(cv::Point2f));
  }
};

// What every frame's fits share within one recovery.
struct FitSetup {
  const RecoverOptions& o;
  const std::vector<Solid>& solids;
  const std::vector<Vector3d>& samples;          // surface samples (the silhouette check)
  const std::vector<Vector3d>& outline_samples;  // outline samples (the outline, the solids)
  const StereoCalibration& cal;
};

// A fit's rotation prior: the rotation it is pulled toward, and its scale [rad].
struct RotationPrior {
  Matrix3d R;
  double scale = 0;
};

// The last accepted rotation is a prior for up to a second, weaker as the gap grows; a fit is
// warm-started from it (besides any cold starts) when it is younger than kWarmStartGap.
constexpr double kPriorGap = 1.0, kWarmStartGap = 0.25;  // [s]
std::optional<RotationPrior> PriorAfter(const std::optional<Pose>& last, double gap) {
  if (!last || gap >= kPriorGap) return std::nullopt;
  return RotationPrior{last->R, kPriorTurn + kPriorTurnRate * gap};
}

ShapeFit MakeFit(const FitSetup& s, const FrameEvidence& e, const std::vector<Vector3d>& points,
                 const std::optional<RotationPrior>& prior) {
  ShapeFit fit(s.o.shape, points);
  fit.SetOutline(&e.outline);
  if (!s.solids.empty()) fit.SetSolids(&s.solids, &s.outline_samples);
  if (prior) fit.SetRotationPrior(prior->R, prior->scale);
  return fit;
}

// `initial` (a fit by `fit`) fitted again to its inliers alone (boundary pixels of mixed depth
// pull even a robust fit), then the frame's checks; `why` is left empty when the fit is
// accepted, else says why not.
FitResult Refine(const FitSetup& s, const FrameEvidence& e, const ShapeFit& fit,
                 const FitResult& initial, const std::optional<RotationPrior>& prior,
                 std::string* why) {
  const RecoverOptions& o = s.o;
  FitResult refined = initial;
  const std::vector<Vector3d> inliers = fit.Inliers(initial.pose);
  if (static_cast<int>(inliers.size()) >= o.min_points) {
    refined = MakeFit(s, e, inliers, prior).Run(initial.pose);
  }
  const double contradicted = SilhouetteContradiction(s.samples, refined.pose, e.view, s.cal);
  const double seen =
      double(e.points) / ExpectedPixels(o.shape, refined.pose.centre, e.camera, s.cal);
  // Inliers before the refit too (the refit sees its inliers only): a pose the outline holds
  // where the points do not lie on its surface is ambiguous.
  const double inlier_fraction = std::min(refined.inlier_fraction, initial.inlier_fraction);
  if (inlier_fraction < kMinInlierFraction || refined.rms > o.max_fit_rms) {
    *why = core::Format("poor shape fit (rms %.1f mm, %.0f %% inliers)", 1e3 * refined.rms,
                        100 * inlier_fraction);
  } else if (contradicted > kMaxContradiction) {
    *why = core::Format(
        "the fitted shape would hide background the camera sees (%.0f %% of its outline)",
        100 * contradicted);
  } else if (seen < o.min_visible_fraction) {
    *why = core::Format("mostly hidden (%.0f %% of its outline has depth)", 100 * seen);
  }
  return refined;
}

// Whether `p` differs from each of `kept` by 5 mm or 0.1 rad (up to the shape's symmetries).
bool Distinct(const ObjectShape& shape, const std::vector<Candidate>& kept, const Pose& p) {
  for (const Candidate& c : kept) {
    if ((c.pose.centre - p.centre).norm() < 0.005 && Turn(shape, c.pose.R, p.R) < 0.1) return false;
  }
  return true;
}

// `fit` (made with `prior`) run from `start`, its silhouette checked before the refit and the
// frame's checks after it (Refine); none if any rejects it. The fits of the backward pass and
// the turned starts.
std::optional<FitResult> AcceptedFit(const FitSetup& s, const FrameEvidence& e, const ShapeFit& fit,
                                     const Pose& start, const std::optional<RotationPrior>& prior) {
  const FitResult initial = fit.Run(start);
  if (SilhouetteContradiction(s.samples, initial.pose, e.view, s.cal) > kMaxContradiction)
    return std::nullopt;
  std::string why;
  const FitResult refined = Refine(s, e, fit, initial, prior, &why);
  if (!why.empty()) return std::nullopt;
  return refined;
}

// Turned starts (docs/perception.md, step 4): the rotation prior holds an ambiguous fit, and in
// a fast turn it holds the fit back; where it holds the frame's best fit `best` against its
// data (the prior's share of its cost over kPriorStrain robust units), the frame is fitted
// again without the prior from the last estimate `last` turned kTurnedStart about each of the
// object's axes, either way (a cylinder's spin axis left out: its spin is not seen). A fit that
// passes the frame's checks, lies within kTurnedShift of the best fit's centre (a turn, not
// another place along the object) and that the data prefers by kTurnedMargin robust units
// joins the frame's candidates, for the path to choose. Eraser seed 19, turning 90 deg in 0.7 s
// under the hand: every forward fit lagged the turn, 37-69 deg, while in five of those frames a
// fit started at the true pose settles within 5 deg of it at a data cost 16-37 units below every
// candidate. Counts into `turned`.
constexpr double kPriorStrain = 5;         // [robust units]
constexpr double kTurnedStart = M_PI / 4;  // [rad]
constexpr double kTurnedShift = 0.015;     // [m]
constexpr double kTurnedMargin = 20;       // [robust units]
void FitTurned(const FitSetup& s, const FrameEvidence& e, const Pose& last, const FitResult& best,
               std::vector<Candidate>* candidates, TurnedStarts* turned) {
  if ((best.cost - best.data_cost) / kRobustUnit <= kPriorStrain) return;
  ++turned->frames_strained;
  const bool cylinder = s.o.shape.kind == ObjectShape::Kind::kCylinder;
  const ShapeFit free = MakeFit(s, e, e.fit_points, std::nullopt);
  for (int axis = 0; axis < (cylinder ? 2 : 3); ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      Pose start = last;
      start.R = last.R * Exp(sign * kTurnedStart * Vector3d::Unit(axis));
      const std::optional<FitResult> fitted = AcceptedFit(s, e, free, start, std::nullopt);
      if (!fitted || (fitted->pose.centre - best.pose.centre).norm() > kTurnedShift ||
          fitted->data_cost > best.data_cost - kTurnedMargin * kRobustUnit ||
          !Distinct(s.o.shape, *candidates, fitted->pose))
        continue;
      candidates->push_back({fitted->pose, fitted->data_cost, 0.0, Candidate::From::kTurned});
      ++turned->added;
    }
  }
}

// The backward pass (docs/perception.md, step 7): the frames fitted again, the last first, each
// warm-started from the next frame's backward estimate with the same rotation prior as the
// forward pass. Where the object turns fast under a hand, the prior holds the forward fits
// behind the turn (up to tens of degrees: each frame pulled toward a last estimate that lags
// already); the backward fits lag the other way, from where the turn ends. A backward fit that
// passes the frame's checks and differs from its forward fits is one more candidate for the
// path. Each chain starts where the forward pass has a fit and no backward estimate younger than
// kWarmStartGap is at hand (the forward pass's cold starts are not repeated).
// Counts into `pass` (one more piece).
void FitBackward(const FitSetup& s, const std::vector<FrameEvidence>& evidence,
                 std::vector<std::vector<Candidate>>* candidates, BackwardPass* pass) {
  ++pass->pieces;
  std::optional<Pose> next;
  double next_t = 0;
  for (auto it = evidence.rbegin(); it != evidence.rend(); ++it) {
    const FrameEvidence& e = *it;
    std::vector<Candidate>& kept = (*candidates)[e.k];
    const double gap = next_t - e.t;
    if (!next || gap >= kWarmStartGap) {
      if (!kept.empty()) {
        next = kept.front().pose;
        next_t = e.t;
      }
      continue;
    }
    const std::optional<RotationPrior> prior = PriorAfter(next, gap);
    const ShapeFit fit = MakeFit(s, e, e.fit_points, prior);
    const std::optional<FitResult> fitted = AcceptedFit(s, e, fit, *next, prior);
    if (!fitted) continue;
    ++pass->frames_fitted;
    next = fitted->pose;
    next_t = e.t;
    if (!kept.empty() && Distinct(s.o.shape, kept, fitted->pose)) {
      kept.push_back({fitted->pose, fitted->data_cost, 0.0, Candidate::From::kBackward});
      ++pass->added;
    }
  }
}

}  // namespace

// Every measured frame of a box turned flush on a plate it is pressed on (FlushOnPlate). Where
// that turned the contact face onto the plate, the fit had another face there: under the hand
// the eraser's fits roll a quarter turn about its long axis, and the fits of the frames just
// before and after it, on its way to the board and away, followed the same rolled fit (the
// path keeps a run of fits that agree) while they are not yet on the plate. So the same turn,
// in the object's frame, goes on to the measured frames next to it, in either direction, for as
// long as each follows the one before it (within kCarryGap and kCarryTurn) and was not itself
// on a plate.
PressedOnPlate PressOnPlates(const ObjectShape& shape, const std::vector<TrackEntity>& entities,
                             std::vector<TrackFrame>& frames) {
  constexpr double kCarryGap = 0.25;   // [s]
  constexpr double kCarryTurn = 0.35;  // [rad]
  PressedOnPlate pressed;
  const std::size_t n = frames.size();
  std::vector<bool> on_plate(n, false);
  std::vector<Matrix3d> fitted(n, Matrix3d::Identity());  // the rotations before any turn
  std::vector<std::pair<std::size_t, Matrix3d>> turned;   // frame, turn in the object's frame
  for (std::size_t k = 0; k < n; ++k) {
    if (!frames[k].measured || !frames[k].orientation) continue;
    Pose p;
    p.centre = frames[k].position;
    p.R = frames[k].orientation->toRotationMatrix();
    fitted[k] = p.R;
    const std::optional<Pose> flush = FlushOnPlate(shape, p, entities);
    if (!flush) continue;
    on_plate[k] = true;
    ++pressed.flush;
    // A flush turn is at most kFlushTilt; one onto the contact face is a quarter turn or more.
    if (SymmetricAngle(flush->R, p.R) > M_PI / 4) {
      turned.emplace_back(k, p.R.transpose() * flush->R);
      ++pressed.contact_turned;
    }
    frames[k].position = flush->centre;
    frames[k].orientation = Eigen::Quaterniond(flush->R).normalized();
  }
  std::vector<bool> carried(n, false);
  for (const auto& [from, turn] : turned) {
    for (const int step : {-1, 1}) {
      Matrix3d previous = fitted[from];
      double previous_t = frames[from].t;
      for (std::size_t j = from + step; j < n; j += step) {  // wraps past 0 to >= n
        TrackFrame& f = frames[j];
        if (!f.measured || !f.orientation) continue;
        if (on_plate[j] || carried[j] || std::abs(f.t - previous_t) > kCarryGap) break;
        // The box's symmetric rotation nearest the one before it: the turn is in that frame.
        const Matrix3d R = NearestSymmetric(fitted[j], previous);
        if (SymmetricAngle(R, previous) > kCarryTurn) break;
        f.orientation = Eigen::Quaterniond(R * turn).normalized();
        carried[j] = true;
        ++pressed.carried;
        previous = R;
        previous_t = f.t;
      }
    }
  }
  return pressed;
}

Recovery Recover(const Demonstration& demo, const RecoverOptions& o) {
  CheckStereoOptions(o.stereo);
  SAKI_THROW_UNLESS(!o.object_id.empty(), "recover: no object id given");
  SAKI_THROW_UNLESS(std::isfinite(o.backward_pass_memory_mb) && o.backward_pass_memory_mb >= 0,
                    core::Format("recover: backward_pass_memory_mb must be >= 0 (found %g)",
                                 o.backward_pass_memory_mb));
  SAKI_THROW_UNLESS(std::isfinite(o.depth_step) && o.depth_step >= 0 && o.depth_step_margin >= 0,
                    core::Format("recover: depth_step must be >= 0 px (found %g) and "
                                 "depth_step_margin >= 0 px (found %d)",
                                 o.depth_step, o.depth_step_margin));
  SAKI_THROW_UNLESS(
      o.shape.size.allFinite() &&
          (o.shape.kind == ObjectShape::Kind::kBox
               ? (o.shape.size.array() > 0).all()
               : o.shape.size[0] > 0 && o.shape.size[1] > 0 && o.shape.inner_radius >= 0 &&
                     o.shape.inner_radius < o.shape.size[0] && o.shape.bottom_thickness >= 0 &&
                     o.shape.bottom_thickness < o.shape.size[1]),
      "recover: the object's shape needs positive sizes (and a wall inside its radius)");
  if (o.shape.contact_normal) {
    const Vector3d& c = *o.shape.contact_normal;
    SAKI_THROW_UNLESS(
        c.allFinite() && c.norm() > 1e-9 && c.cwiseAbs().maxCoeff() > (1 - 1e-6) * c.norm(),
        core::Format("recover: the contact normal (%g, %g, %g) must lie along one of the box's "
                     "axes (a face's outward normal)",
                     c.x(), c.y(), c.z()));
  }
  const auto known = std::find(demo.mask_ids.begin(), demo.mask_ids.end(), o.object_id);
  if (known == demo.mask_ids.end()) {
    std::string ids;
    for (const std::string& id : demo.mask_ids) ids += (ids.empty() ? "" : ", ") + id;
    throw Error((demo.dir / "masks" / o.object_id).string() +
                " is missing (mask folders: " + (ids.empty() ? "none" : ids) + ")");
  }
  const StereoCalibration& cal = demo.calibration;
  DepthSource depth(demo, o);
  Recovery out;
  const auto start = Clock::now();
  const double extent = o.shape.kind == ObjectShape::Kind::kCylinder
                            ? std::hypot(2 * o.shape.size[0], o.shape.size[1])
                            : o.shape.size.norm();

  // --- static entities, pooled over frames spread across the demonstration (first: the solid
  // ones bound the object's fits)
  std::vector<TrackEntity> entities;
  std::vector<Solid> solids;
  std::vector<std::string> entity_ids = o.entity_ids;
  if (entity_ids.empty()) {
    for (const std::string& id : demo.mask_ids) {
      if (id != o.object_id) entity_ids.push_back(id);
    }
  }
  for (const std::string& id : entity_ids) {
    SAKI_THROW_UNLESS(
        std::find(demo.mask_ids.begin(), demo.mask_ids.end(), id) != demo.mask_ids.end(),
        (demo.dir / "masks" / id).string() + " is missing (entity " + id + ")");
    std::vector<Vector3d> pooled;
    Vector3d camera = Vector3d::Zero();
    int used = 0;
    const int n = static_cast<int>(demo.frames.size());
    const int count = std::min(o.entity_frames, n);
    for (int i = 0; i < count; ++i) {
      const int k =
          count == 1 ? 0 : static_cast<int>(std::lround(double(i) * (n - 1) / (count - 1)));
      cv::Mat mask = ReadMask(demo.Mask(id, demo.frames[k]), cal);
      if (mask.empty() || cv::countNonZero(mask) == 0) continue;
      cv::erode(mask, mask, Disc(o.mask_erosion));
      const CameraPose& pose = demo.poses[static_cast<std::size_t>(k)];
      const std::vector<Vector3d> cloud =
          Cloud(mask, demo.frames[k], pose.X_WC, cal, depth, &out.depth_seconds, o, /*stride=*/2);
      pooled.insert(pooled.end(), cloud.begin(), cloud.end());
      camera += pose.X_WC.translation();
      ++used;
    }
    SAKI_THROW_UNLESS(used > 0, (demo.dir / "masks" / id).string() +
                                    ": no non-empty mask in the frames sampled for the entity");
    entities.push_back(FitEntity(id, pooled, camera / used));
    if (std::find(o.solid_classes.begin(), o.solid_classes.end(), entities.back().class_name) !=
        o.solid_classes.end()) {
      solids.push_back(SolidOf(entities.back(), pooled));
    }
  }
  // --- the object, frame by frame
  std::vector<TrackFrame> frames;
  std::vector<bool> in_contact;
  std::optional<Pose> last;
  double last_t = -1e9;
  std::vector<std::vector<Candidate>> frame_candidates;  // per frame, the best first
  // Per frame, a box's: the hand's points with depth (subsampled) where it touches the object.
  std::vector<std::vector<Vector3d>> hand_points;
  const bool is_box = o.shape.kind == ObjectShape::Kind::kBox;
  // The built-in stereo searches ±kSearchMargin px around the object's last disparity (a
  // quarter to half of the full range's work); the full range until the first fit.
  std::optional<double> last_disparity;
  auto SearchRange = [&](const std::optional<double>& d) -> std::optional<std::pair<int, int>> {
    constexpr int kSearchMargin = 24;
    if (!d || !o.adaptive_search) return std::nullopt;
    const int lo = std::max(0, static_cast<int>(std::floor(*d)) - kSearchMargin);
    const int count = std::min(o.stereo.num_disparities, 2 * kSearchMargin + 16);
    return std::pair{lo, count};
  };
  bool any_mask = false;
  const std::vector<Vector3d> samples = SurfaceSamples(o.shape);
  const std::vector<Vector3d> outline_samples = OutlineSamples(o.shape);
  const FitSetup setup{o, solids, samples, outline_samples, cal};
  std::vector<FrameEvidence> evidence;  // of the frames fitted, for the backward pass
  double evidence_bytes = 0;
  // The backward pass over the frames kept so far, which it then lets go.
  auto PassBackward = [&] {
    if (evidence.empty()) return;
    FitBackward(setup, evidence, &frame_candidates, &out.backward);
    evidence.clear();
    evidence_bytes = 0;
  };
  for (std::size_t k = 0; k < demo.frames.size(); ++k) {
    const int frame = demo.frames[k];
    const CameraPose& pose = demo.poses[k];
    FrameReport report;
    report.frame = frame;
    report.t = pose.t;
    TrackFrame tf;
    std::vector<Candidate> candidates;
    tf.t = pose.t;
    tf.measured = false;
    cv::Mat mask = ReadMask(demo.Mask(o.object_id, frame), cal);
    const cv::Mat raw_mask = mask.clone();
    cv::Mat hand;
    bool contact = false;
    if (mask.empty()) {
      report.why_not = "no mask file";
    } else {
      any_mask = any_mask || cv::countNonZero(mask) > 0;
      if (demo.has_hand_masks) {
        hand = ReadMask(demo.HandMask(frame), cal);
        if (!hand.empty()) {
          cv::Mat near, grown;
          cv::dilate(hand, near, Disc(o.hand_margin + 2));
          contact = cv::countNonZero(near & mask) >= 5;
          cv::dilate(hand, grown, Disc(o.hand_margin));
          mask.setTo(0, grown);
        }
      }
      if (o.mask_erosion > 0) cv::erode(mask, mask, Disc(o.mask_erosion));
      report.mask_pixels = cv::countNonZero(mask);
      if (report.mask_pixels == 0) report.why_not = "empty mask";
    }
    in_contact.push_back(contact);
    std::vector<Vector3d> held;
    if (report.why_not.empty()) {
      const Vector3d camera = pose.X_WC.translation();
      FrameEvidence ev;
      ev.k = k;
      ev.t = pose.t;
      ev.camera = camera;
      // Depth over the mask's box grown by half its size: the object's points, and the
      // surroundings a fitted silhouette is checked against.
      View& view = ev.view;
      view.mask = &raw_mask;
      view.hand = &hand;
      view.X_CW = pose.X_WC.Inverse();
      const cv::Rect box = cv::boundingRect(mask);
      // Grown by the object's size in pixels too (at its last distance), so that any pose
      // that covers the mask has its whole silhouette inside (the outline, step 4).
      const int size_px =
          last_disparity ? static_cast<int>(std::ceil(extent * *last_disparity / cal.baseline)) : 0;
      const int grow_x = std::max({10, box.width / 2, size_px});
      const int grow_y = std::max({10, box.height / 2, size_px});
      view.roi = cv::Rect(box.x - grow_x, box.y - grow_y, box.width + 2 * grow_x,
                          box.height + 2 * grow_y) &
                 cv::Rect(0, 0, cal.width, cal.height);
      const auto depth_start = Clock::now();
      view.disparity = depth.Disparity(frame, view.roi, SearchRange(last_disparity));
      out.depth_seconds += Seconds(depth_start);
      ComputeNearMasks(&view);
      if (is_box && contact) {  // the hand's points, away from its mask's mixed-depth rim
        cv::Mat inner;
        cv::erode(hand, inner, Disc(1));
        held = Subsample(CloudFromDisparity(inner, view.disparity, view.roi, pose.X_WC, cal, o),
                         kHoldPointsKept);
      }
      std::vector<Vector3d> points = RemoveOutliers(
          CloudFromDisparity(mask, view.disparity, view.roi, pose.X_WC, cal, o), camera, extent);
      report.points = static_cast<int>(points.size());
      if (report.points < o.min_points) {
        report.why_not = core::Format("%d points with depth", report.points);
      } else {
        ev.fit_points = Subsample(points, o.max_fit_points);
        ev.points = report.points;
        const std::vector<Vector3d>& fit_points = ev.fit_points;
        const double gap = pose.t - last_t;
        const bool recent = last && gap < kWarmStartGap;
        const std::optional<RotationPrior> prior = PriorAfter(last, gap);
        // From the previous estimate when it is recent (for a ring or a cup also shifted by its
        // wall toward and away from the camera: a warm start can sit in the close-fitting
        // minimum one wall off, and a fast turn, a pour, takes it there), and always from cold
        // starts too (a fit gone wrong in the frame before). The points and the outline decide:
        // the outline pins what the visible surface alone leaves loose (a box's 5 cm side from
        // its 4 cm side; a cylinder held with only its top band seen leans; docs/perception.md,
        // step 4). Of the fits whose silhouette the surroundings allow, the lowest robust cost
        // wins.
        ev.outline = MakeOutline(outline_samples, view, raw_mask, hand, points, cal);
        const ShapeFit fit = MakeFit(setup, ev, fit_points, prior);
        std::vector<FitResult> fits;
        if (recent) {
          fits.push_back(fit.Run(*last));
          for (const Pose& shifted : WallShifted(o.shape, *last, camera)) {
            fits.push_back(fit.Run(shifted));
          }
        }
        for (const Pose& cold : ColdStarts(o.shape, fit_points, camera))
          fits.push_back(fit.Run(cold));
        std::vector<double> contradiction;
        for (const FitResult& f : fits) {
          contradiction.push_back(SilhouetteContradiction(samples, f.pose, view, cal));
        }
        std::size_t chosen = 0;
        for (std::size_t i = 1; i < fits.size(); ++i) {
          const bool ok_i = contradiction[i] <= kMaxContradiction;
          const bool ok_c = contradiction[chosen] <= kMaxContradiction;
          if (ok_i != ok_c ? ok_i
                           : (ok_i ? fits[i].cost < fits[chosen].cost
                                   : contradiction[i] < contradiction[chosen])) {
            chosen = i;
          }
        }
        const FitResult best = Refine(setup, ev, fit, fits[chosen], prior, &report.why_not);
        report.fit_rms = best.rms;
        if (report.why_not.empty()) {
          // The frame's candidates for the track-level choice below: the best fit and up to
          // kAlternatives others that pass the same checks and differ from those kept.
          candidates.push_back({best.pose, best.data_cost});
          std::vector<std::size_t> order(fits.size());
          std::iota(order.begin(), order.end(), std::size_t{0});
          std::sort(order.begin(), order.end(),
                    [&](std::size_t a, std::size_t b) { return fits[a].cost < fits[b].cost; });
          for (const std::size_t i : order) {
            if (candidates.size() > kAlternatives) break;
            if (i == chosen || contradiction[i] > kMaxContradiction) continue;
            if (!Distinct(o.shape, candidates, fits[i].pose)) continue;
            std::string why;
            const FitResult alternative = Refine(setup, ev, fit, fits[i], prior, &why);
            if (why.empty() && Distinct(o.shape, candidates, alternative.pose))
              candidates.push_back({alternative.pose, alternative.data_cost});
          }
          if (o.turned_starts && recent)
            FitTurned(setup, ev, *last, best, &candidates, &out.turned);
          const Pose& p = best.pose;
          const double Z = (pose.X_WC.Inverse() * p.centre).z();
          if (Z > 0) last_disparity = cal.fx * cal.baseline / Z;
          last = p;
          last_t = pose.t;
        }
        if (o.backward_pass) {
          view.mask = view.hand = nullptr;  // the frame's masks are not kept
          const double bytes = ev.Bytes();
          // (the frames kept so far are those before this one: their candidates are in)
          if (evidence_bytes + bytes > 1e6 * o.backward_pass_memory_mb) PassBackward();
          evidence_bytes += bytes;
          evidence.push_back(std::move(ev));
        }
      }
    }
    frame_candidates.push_back(std::move(candidates));
    hand_points.push_back(std::move(held));
    frames.push_back(tf);
    out.frames.push_back(report);
  }
  SAKI_THROW_UNLESS(
      any_mask, (demo.dir / "masks" / o.object_id).string() + ": no frame has a non-empty mask");
  // --- the backward pass (what is left of it): more candidates, from the frames after each one
  PassBackward();
  evidence.shrink_to_fit();
  // --- the track-level choice among each frame's candidates (ConsistentPath)
  std::vector<Pose> chosen_pose(frames.size());
  {
    std::vector<double> times;
    for (const TrackFrame& f : frames) times.push_back(f.t);
    std::vector<int> chosen = ConsistentPath(o.shape, frame_candidates, times);
    // A box held by a hand: the candidates the hand's hold disagrees with cost more, and the
    // path is chosen again (step 7).
    if (is_box) {
      if (std::optional<HandHold> found =
              FindHoldReference(frame_candidates, chosen, in_contact, hand_points)) {
        HandHold& hold = *found;
        for (std::size_t k = 0; k < frames.size(); ++k) {
          bool checked = false;
          for (Candidate& c : frame_candidates[k]) {
            const std::optional<Vector3d> d = HoldDirection(c.pose, hand_points[k]);
            if (!d) continue;
            c.hold = HoldCost(HoldTurn(*d, hold.direction));
            checked = true;
          }
          hold.frames_checked += checked ? 1 : 0;
        }
        const std::vector<int> again = ConsistentPath(o.shape, frame_candidates, times);
        for (std::size_t k = 0; k < frames.size(); ++k) {
          hold.frames_changed += again[k] != chosen[k] ? 1 : 0;
        }
        chosen = again;
        out.hold = hold;
      }
    }
    for (std::size_t k = 0; k < frames.size(); ++k) {
      if (frame_candidates[k].empty()) continue;
      if (chosen[k] < 0) {
        out.frames[k].why_not = "off the track's most consistent path";
        continue;
      }
      const Candidate& c = frame_candidates[k][static_cast<std::size_t>(chosen[k])];
      out.backward.chosen += c.from == Candidate::From::kBackward ? 1 : 0;
      out.turned.chosen += c.from == Candidate::From::kTurned ? 1 : 0;
      const Pose& p = c.pose;
      chosen_pose[k] = p;
      TrackFrame& tf = frames[k];
      if (o.shape.kind == ObjectShape::Kind::kCylinder) {
        tf.rotation = RotationObserved::kAxis;
        tf.axis = p.R.col(2);  // its sign is settled below, once outliers are out
      } else {
        tf.rotation = RotationObserved::kFull;
        tf.orientation = Eigen::Quaterniond(p.R).normalized();
      }
      tf.position = p.centre;
      tf.measured = true;
      out.frames[k].measured = true;
    }
  }
  // --- frames that disagree with their neighbours (a wrong fit, usually under heavy
  // occlusion): the measured frames within ±kWindow predict each frame by a straight line
  // (least squares in time); the frame farthest from its prediction, if beyond kJump (or, with
  // an axis, kTurn from the neighbours' mean axis), is dropped, and the test repeats. A frame
  // with fewer than two measured neighbours in its window is dropped too.
  {
    constexpr double kJump = 0.02, kTurn = 0.4;
    // ±0.25 s, or 2.5 frame intervals for a slow recording
    std::vector<double> steps;
    for (std::size_t k = 1; k < frames.size(); ++k) steps.push_back(frames[k].t - frames[k - 1].t);
    const double kWindow = std::max(0.25, 2.5 * Median(steps));
    // The frame's deviation from the measured frames within kWindow on one side (side < 0:
    // before it, > 0: after it) or on both (0), in units of the tolerances; none with fewer
    // than two such frames.
    auto deviation_from = [&](std::size_t k, int side) -> std::optional<double> {
      double st = 0, n = 0;
      Vector3d sp = Vector3d::Zero(), spt = Vector3d::Zero(), axis = Vector3d::Zero();
      double stt = 0;
      std::vector<double> turns;  // a box's: to each neighbour's rotation
      const std::optional<Matrix3d> Rk =
          frames[k].orientation ? std::optional(frames[k].orientation->toRotationMatrix())
                                : std::nullopt;
      for (std::size_t j = 0; j < frames.size(); ++j) {
        const double dt = frames[j].t - frames[k].t;
        if (j == k || !frames[j].measured || std::abs(dt) > kWindow) continue;
        if ((side < 0 && dt > 0) || (side > 0 && dt < 0)) continue;
        n += 1;
        st += dt;
        stt += dt * dt;
        sp += frames[j].position;
        spt += frames[j].position * dt;
        if (frames[j].axis && frames[k].axis) {
          axis += frames[j].axis->dot(*frames[k].axis) < 0 ? Vector3d(-*frames[j].axis)
                                                           : *frames[j].axis;
        }
        if (Rk && frames[j].orientation) {
          turns.push_back(SymmetricAngle(frames[j].orientation->toRotationMatrix(), *Rk));
        }
      }
      if (n < 2) return std::nullopt;
      // p(dt) = a + b dt fitted to the neighbours; the prediction at dt = 0 is a.
      const double det = n * stt - st * st;
      const Vector3d predicted =
          det > 1e-12 ? Vector3d((stt * sp - st * spt) / det) : Vector3d(sp / n);
      double score = (frames[k].position - predicted).norm() / kJump;
      // A box: the median turn to the neighbours' rotations (each up to the box's symmetries).
      if (!turns.empty()) score = std::max(score, Median(turns) / kTurn);
      if (frames[k].axis && axis.norm() > 1e-9) {
        const double turn =
            std::acos(std::min(1.0, std::abs(axis.normalized().dot(*frames[k].axis))));
        score = std::max(score, turn / kTurn);
      }
      return score;
    };
    // A frame agrees when it agrees with the frames on both sides, or with those on one side: a
    // hand that stops an object against a board turns its path within the window, and the
    // frames before the corner follow the path before it, those after it the path after it.
    auto deviation = [&](std::size_t k) {
      std::optional<double> best;
      for (const int side : {0, -1, 1}) {
        const std::optional<double> d = deviation_from(k, side);
        if (d && (!best || *d < *best)) best = d;
      }
      return best.value_or(1.5);  // an isolated fit amid rejected frames is not trusted
    };
    for (;;) {
      std::size_t worst = frames.size();
      double worst_score = 1.0;
      for (std::size_t k = 0; k < frames.size(); ++k) {
        if (!frames[k].measured) continue;
        const double score = deviation(k);
        if (score > worst_score) {
          worst_score = score;
          worst = k;
        }
      }
      if (worst == frames.size()) break;
      frames[worst].measured = false;
      out.frames[worst].measured = false;
      out.frames[worst].why_not = "disagrees with the neighbouring frames";
    }
    // A short run of measured frames between gaps (no measured frame within kWindow on either
    // side) has only itself to agree with: one spanning less than kMinRunSpan is dropped too
    // (at 30 Hz up to 4 frames; at 10 Hz up to 2).
    constexpr double kMinRunSpan = 0.12;  // [s]
    for (std::size_t k = 0; k < frames.size();) {
      if (!frames[k].measured) {
        ++k;
        continue;
      }
      std::size_t end = k;
      for (std::size_t j = k + 1; j < frames.size(); ++j) {
        if (frames[j].t - frames[end].t > kWindow) break;
        if (frames[j].measured) end = j;
      }
      if (frames[end].t - frames[k].t < kMinRunSpan) {
        for (std::size_t j = k; j <= end; ++j) {
          if (!frames[j].measured) continue;
          frames[j].measured = false;
          out.frames[j].measured = false;
          out.frames[j].why_not = "too few measured frames around it to check it against";
        }
      }
      k = end + 1;
    }
  }
  // --- resting contact: until the hand first touches the object, and after it has let go for
  // good, the object does not move. The measured frames there (up to the first one kMovedDistance
  // from where it rests: the median of the first 0.2 s, or of the last) get one pose, their fits'
  // mean, standing on a solid's top when it lies on one (FitResting).
  if (o.resting_contact) {
    const std::size_t n = frames.size();
    auto RestsAt = [&](const std::vector<std::size_t>& order) {
      // The measured frames of `order` (in time from the rest outward) up to the first that moved.
      // Not on into the frames the hand touches: measured it made the departure abrupt (the first
      // centimetre of the lift held at rest), the bundled can skill's lift twice as fast.
      std::vector<double> xs, ys, zs;
      std::optional<double> t0;
      for (const std::size_t k : order) {
        if (!frames[k].measured) continue;
        if (!t0) t0 = frames[k].t;
        if (std::abs(frames[k].t - *t0) > 0.2) break;
        xs.push_back(frames[k].position.x());
        ys.push_back(frames[k].position.y());
        zs.push_back(frames[k].position.z());
      }
      std::vector<std::size_t> span;
      if (xs.empty()) return span;
      const Vector3d rest(Median(xs), Median(ys), Median(zs));
      for (const std::size_t k : order) {
        if (!frames[k].measured) continue;
        if ((frames[k].position - rest).norm() >= kMovedDistance) break;
        span.push_back(k);
      }
      return span;
    };
    // Before the first touch, and after the last one.
    std::vector<std::size_t> before, after;
    std::size_t first_touch = n, last_touch = 0;
    for (std::size_t k = 0; k < n; ++k) {
      if (!in_contact[k]) continue;
      first_touch = std::min(first_touch, k);
      last_touch = k + 1;
    }
    for (std::size_t k = 0; k < first_touch; ++k) before.push_back(k);
    for (std::size_t k = n; k-- > last_touch;) after.push_back(k);
    std::vector<std::size_t> spans[2] = {RestsAt(before), RestsAt(after)};
    std::reverse(spans[1].begin(), spans[1].end());
    // Never touched and never moved: one span.
    if (!spans[0].empty() && !spans[1].empty() && spans[1].front() <= spans[0].back()) {
      spans[1].clear();
    }
    for (int i = 0; i < 2; ++i) {
      const std::vector<std::size_t>& span = spans[i];
      if (static_cast<int>(span.size()) < kMinRestingFrames) continue;
      std::vector<Pose> poses;
      for (const std::size_t k : span) poses.push_back(chosen_pose[k]);
      const RestingFit rest = FitResting(o.shape, poses, solids, entities, outline_samples);
      for (const std::size_t k : span) {
        frames[k].position = rest.pose.centre;
        if (frames[k].rotation == RotationObserved::kAxis) {
          frames[k].axis = rest.pose.R.col(2);
        } else {
          frames[k].orientation = Eigen::Quaterniond(rest.pose.R).normalized();
        }
      }
      RestingSpan report{frames[span.front()].t,
                         frames[span.back()].t,
                         static_cast<int>(span.size()),
                         rest.support,
                         {}};
      if (i == 1) {
        report.set_down = SetDownOntoRest(frames, in_contact, span.front());
      }
      out.resting.push_back(report);
    }
  }
  // --- smoothing: each measured frame's cylinder axis becomes the mean of the sign-aligned axes
  // of the measured frames within ±smoothing_window (and, if asked, its position the local
  // straight-line fit, least squares in time: off by default, a hand's accelerations bend the
  // path within 0.1 s more than the fit's noise).
  if (o.smoothing_window > 0) {
    std::vector<TrackFrame> smoothed = frames;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      if (!frames[k].measured) continue;
      double n = 0, st = 0, stt = 0;
      Vector3d sp = Vector3d::Zero(), spt = Vector3d::Zero(), axis = Vector3d::Zero();
      for (std::size_t j = 0; j < frames.size(); ++j) {
        const double dt = frames[j].t - frames[k].t;
        if (!frames[j].measured || std::abs(dt) > o.smoothing_window) continue;
        n += 1;
        st += dt;
        stt += dt * dt;
        sp += frames[j].position;
        spt += frames[j].position * dt;
        if (frames[j].axis && frames[k].axis && frames[k].rotation == RotationObserved::kAxis) {
          axis += frames[j].axis->dot(*frames[k].axis) < 0 ? Vector3d(-*frames[j].axis)
                                                           : *frames[j].axis;
        }
      }
      const double det = n * stt - st * st;
      if (n >= 3 && det > 1e-12 && o.smooth_positions) {
        smoothed[k].position = (stt * sp - st * spt) / det;
      }
      if (n >= 3 && axis.norm() > 1e-9) smoothed[k].axis = axis.normalized();
      if (frames[k].orientation) {
        // A box: the mean of the neighbours' rotations, each turned by the box symmetry that
        // brings it nearest to this frame's (quaternions sign-aligned, averaged, normalised).
        const Eigen::Quaterniond qk = *frames[k].orientation;
        const Matrix3d Rk = qk.toRotationMatrix();
        Eigen::Vector4d sum = Eigen::Vector4d::Zero();
        int count = 0;
        for (std::size_t j = 0; j < frames.size(); ++j) {
          if (!frames[j].measured || !frames[j].orientation ||
              std::abs(frames[j].t - frames[k].t) > o.smoothing_window)
            continue;
          Eigen::Quaterniond q(NearestSymmetric(frames[j].orientation->toRotationMatrix(), Rk));
          if (q.coeffs().dot(qk.coeffs()) < 0) q.coeffs() = -q.coeffs();
          sum += q.coeffs();
          ++count;
        }
        if (count >= 3) smoothed[k].orientation = Eigen::Quaterniond(sum.normalized());
      }
    }
    frames = std::move(smoothed);
  }
  // --- pressed on a plate (FlushOnPlate), after the smoothing (which would average it away at
  // the contact's ends): a pressed eraser's fits lean 3-7 degrees out of the board's plane
  // (mostly under the hand), the board as a solid made it worse
  if (o.flush_on_plates) {
    out.pressed = PressOnPlates(o.shape, entities, frames);
  }
  // --- standing on a support (internal::LevelOnSupport): under the approaching hand the fits of
  // an object still on the table tilt with the depth's noise
  if (o.level_on_supports) {
    out.levelled = internal::LevelOnSupports(o.shape, solids, entities, frames);
  }
  // --- rotation: continuous through the track (a cylinder's axis sign and a box's symmetric
  // turns are not observable), starting upright
  {
    Matrix3d previous = Matrix3d::Identity();
    bool first_full = true;
    // Across a gap the axis is predicted from the last measured axis turning at the rate seen
    // over the 0.1 s or more before it, so a vessel that pours while unseen keeps its sign.
    std::vector<std::pair<double, Vector3d>> history;
    for (TrackFrame& f : frames) {
      if (!f.measured) continue;
      if (f.rotation == RotationObserved::kAxis) {
        Vector3d predicted = previous.col(2);
        if (!history.empty()) {
          const auto& [t1, a1] = history.back();
          const std::pair<double, Vector3d>* base = nullptr;
          for (auto it = history.rbegin(); it != history.rend(); ++it) {
            if (t1 - it->first >= 0.1) {
              base = &*it;
              break;
            }
          }
          const Vector3d n = base ? Vector3d(base->second.cross(a1)) : Vector3d::Zero();
          if (base && n.norm() > 1e-9 && t1 - base->first < 0.5) {
            const double rate = std::atan2(n.norm(), base->second.dot(a1)) / (t1 - base->first);
            const double turn = std::min(rate * (f.t - t1), 1.5);
            predicted = Eigen::AngleAxisd(turn, n.normalized()) * a1;
          }
        }
        if (f.axis->dot(predicted) < 0) f.axis = -*f.axis;
        previous = RotationFromZ(*f.axis);
        history.emplace_back(f.t, *f.axis);
      } else if (f.rotation == RotationObserved::kFull) {
        const Matrix3d R = f.orientation->toRotationMatrix();
        Matrix3d nearest = R;
        if (first_full) {
          // The symmetric rotation that is most upright, then x most along the first fit's.
          for (const Matrix3d& S : BoxSymmetries()) {
            if ((R * S).col(2).z() > nearest.col(2).z() + 1e-9) nearest = R * S;
          }
          first_full = false;
        } else {
          nearest = NearestSymmetric(R, previous);
        }
        Eigen::Quaterniond q(nearest);
        q.normalize();
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        f.orientation = q;
        f.axis = q * Vector3d::UnitZ();
        previous = nearest;
      }
    }
  }
  // --- gaps: bridged linearly and flagged; unmeasured ends dropped
  std::size_t first = 0, last_k = frames.size();
  while (first < frames.size() && !frames[first].measured) ++first;
  while (last_k > first && !frames[last_k - 1].measured) --last_k;
  SAKI_THROW_UNLESS(last_k - first >= 2,
                    core::Format("recover %s: fewer than two frames measured (of %zu)",
                                 o.object_id.c_str(), frames.size()));
  for (std::size_t k = first; k < last_k; ++k) {
    if (frames[k].measured) continue;
    std::size_t b = k;
    while (!frames[b].measured) ++b;
    const TrackFrame& A = frames[k - 1];
    const TrackFrame& B = frames[b];
    for (std::size_t j = k; j < b; ++j) {
      const double w = (frames[j].t - A.t) / (B.t - A.t);
      frames[j].position = (1 - w) * A.position + w * B.position;
      frames[j].rotation = RotationObserved::kNone;
      frames[j].axis.reset();
      frames[j].orientation.reset();
    }
    k = b;
  }
  ObjectTrack& track = out.track;
  track.format = kTrackFormat;
  track.object_id = o.object_id;
  track.object_class = o.object_class.empty() ? ClassOfId(o.object_id) : o.object_class;
  track.object_axis = Vector3d::UnitZ();
  track.source = "saki recover " + demo.dir.string() + " --object " + o.object_id;
  track.frames.assign(frames.begin() + static_cast<long>(first),
                      frames.begin() + static_cast<long>(last_k));

  // --- the rigid-transport interval
  // Where it rests: the median of the measured positions over the first 0.2 s (one frame's fit
  // wanders by a centimetre along an eraser lying half hidden). It is picked up at the first
  // measured frame 1 cm from there while the hand touches it (when the folder has hand masks).
  std::vector<double> xs, ys, zs;
  for (std::size_t k = first; k < last_k && frames[k].t <= frames[first].t + 0.2; ++k) {
    if (!frames[k].measured) continue;
    xs.push_back(frames[k].position.x());
    ys.push_back(frames[k].position.y());
    zs.push_back(frames[k].position.z());
  }
  const Vector3d rest(Median(xs), Median(ys), Median(zs));
  std::optional<std::size_t> attach;
  for (std::size_t k = first; k < last_k && !attach; ++k) {
    const bool touched = !demo.has_hand_masks || in_contact[k];
    if (frames[k].measured && touched && (frames[k].position - rest).norm() >= kMovedDistance) {
      attach = k;
    }
  }
  if (attach) {
    std::size_t end = last_k - 1;
    if (demo.has_hand_masks) {
      // The hand lets go at the first frame after the attach where it no longer touches the
      // object's mask in two consecutive frames that have masks.
      for (std::size_t k = *attach; k + 1 < frames.size(); ++k) {
        if (!in_contact[k] && !in_contact[k + 1] && !out.frames[k].why_not.starts_with("no mask") &&
            !out.frames[k + 1].why_not.starts_with("no mask")) {
          end = k > *attach ? k - 1 : *attach;
          break;
        }
      }
    }
    out.transport = std::pair{frames[*attach].t, frames[std::min(end, frames.size() - 1)].t};
  }

  track.entities = std::move(entities);
  out.read_seconds = depth.read_seconds();
  out.depth_seconds -= out.read_seconds;
  out.fit_seconds = Seconds(start) - out.depth_seconds - out.read_seconds;
  return out;
}

SetDown SetDownOntoRest(std::vector<TrackFrame>& frames, const std::vector<bool>& touched,
                        std::size_t rest_first) {
  SAKI_THROW_UNLESS(rest_first < frames.size() && touched.size() == frames.size(),
                    "SetDownOntoRest: rest_first or touched does not match the frames");
  const TrackFrame rest_frame = frames[rest_first];
  const Vector3d rest = rest_frame.position;
  constexpr double kBlend = 0.05;  // [m] where the arrival's shift has faded to none
  SetDown out;
  std::size_t away = 0;  // measured frames in a row kMovedDistance or more from the rest
  std::size_t first = rest_first;
  for (std::size_t k = rest_first; k-- > 0;) {
    if (!frames[k].measured) continue;
    if ((frames[k].position - rest).norm() < kMovedDistance) {
      away = 0;
      first = k;
    } else if (++away == 2) {
      break;
    }
  }
  std::vector<std::size_t> stay;
  int held = 0;
  for (std::size_t k = first; k < rest_first; ++k) {
    if (!frames[k].measured) continue;
    stay.push_back(k);
    held += touched[k] ? 1 : 0;
  }
  if (held < kMinRestingFrames) return out;
  std::vector<double> xs, ys, zs;
  for (const std::size_t k : stay) {
    xs.push_back(frames[k].position.x());
    ys.push_back(frames[k].position.y());
    zs.push_back(frames[k].position.z());
  }
  out.offset = rest - Vector3d(Median(xs), Median(ys), Median(zs));
  for (const std::size_t k : stay) {
    frames[k].position = rest;
    frames[k].rotation = rest_frame.rotation;
    frames[k].axis = rest_frame.axis;
    frames[k].orientation = rest_frame.orientation;
  }
  out.stay = static_cast<int>(stay.size());
  for (std::size_t k = first; k-- > 0;) {
    if (!frames[k].measured) continue;
    const double d = (frames[k].position - rest).norm();
    const double w = std::min(1.0, (kBlend - d) / (kBlend - kMovedDistance));
    if (w <= 0) break;
    frames[k].position += w * out.offset;
    ++out.shifted;
  }
  return out;
}

core::SE3 FitShape(const ObjectShape& shape, const std::vector<Vector3d>& points,
                   const core::SE3& start, double* rms) {
  Pose p;
  p.centre = start.translation();
  p.R = start.rotation().matrix();
  const FitResult r = ShapeFit(shape, points).Run(p);
  if (rms) *rms = r.rms;
  return core::SE3(core::SO3::FromMatrix(r.pose.R), r.pose.centre);
}

TrackErrors CompareTracks(const ObjectTrack& recovered, const ObjectTrack& truth,
                          bool symmetric_box) {
  TrackErrors e;
  double sum_p = 0, sum_axis = 0, sum_rot = 0;
  int n_axis = 0, n_rot = 0;
  std::size_t j = 0;
  for (const TrackFrame& f : recovered.frames) {
    if (!f.measured) continue;
    while (j < truth.frames.size() && truth.frames[j].t < f.t - 1e-3) ++j;
    if (j == truth.frames.size()) break;
    const TrackFrame& g = truth.frames[j];
    if (std::abs(g.t - f.t) > 1e-3) continue;
    ++e.frames;
    const double d = (f.position - g.position).norm();
    sum_p += d * d;
    e.position_max = std::max(e.position_max, d);
    if (f.rotation != g.rotation) ++e.observability_mismatches;
    if (f.axis && g.axis) {
      const double a = std::acos(std::clamp(f.axis->dot(*g.axis), -1.0, 1.0));
      sum_axis += a * a;
      ++n_axis;
    }
    if (f.orientation && g.orientation) {
      const Matrix3d A = f.orientation->toRotationMatrix(), B = g.orientation->toRotationMatrix();
      const double a = symmetric_box ? SymmetricAngle(A, B) : RotationAngle(A, B);
      sum_rot += a * a;
      ++n_rot;
    }
  }
  const double deg = 180.0 / M_PI;
  if (e.frames) e.position_rmse = std::sqrt(sum_p / e.frames);
  if (n_axis) e.axis_rmse_deg = deg * std::sqrt(sum_axis / n_axis);
  if (n_rot) e.orientation_rmse_deg = deg * std::sqrt(sum_rot / n_rot);
  return e;
}

}  // namespace saki::perception

#include "grounding/set_down.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/format.h"

namespace saki::grounding {

using Eigen::Vector2d;

double Footprint::Gap(const Vector2d& p) const {
  const Vector2d local = pose.Inverse() * p;
  if (radius > 0) return std::max(0.0, local.norm() - radius);
  return (local.cwiseAbs() - half).cwiseMax(0.0).norm();
}

double Footprint::Depth(const Vector2d& p) const {
  const Vector2d local = pose.Inverse() * p;
  if (radius > 0) return radius - local.norm();
  const Vector2d out = local.cwiseAbs() - half;
  if (out.x() <= 0 && out.y() <= 0) return -out.maxCoeff();
  return -out.cwiseMax(0.0).norm();
}

Footprint Footprint::Of(const scene::Entity& e) {
  Footprint f;
  const core::SE3& X = e.estimate.pose;
  f.pose = core::SE2::FromSE3(X);
  const Eigen::VectorXd& s = e.geometry.size;
  switch (e.geometry.shape) {
    case scene::Shape::kBox:
      f.half = 0.5 * s.head<2>();
      f.top = X.translation().z() + 0.5 * s[2];
      break;
    case scene::Shape::kCylinder:
      f.radius = s[0];
      f.top = X.translation().z() + 0.5 * s[1];
      break;
    case scene::Shape::kSphere:
      f.radius = s[0];
      f.top = X.translation().z() + s[0];
      break;
  }
  return f;
}

Footprint Footprint::Of(const perception::TrackEntity& e) {
  Footprint f;
  f.pose = core::SE2::FromSE3(e.pose);
  f.half = 0.5 * e.size.head<2>();
  f.top = e.pose.translation().z() + 0.5 * e.size.z();
  return f;
}

SetDownShift FindSetDownShift(const SetDownRequest& q) {
  SetDownShift out;
  const double need = q.required_gap + q.object_radius;
  const auto clear = [&](const Vector2d& p) { return q.reference.Gap(p) >= need - 1e-9; };
  const auto supported = [&](const Vector2d& p) {
    return !q.support || q.support->Depth(p) >= q.object_radius - 1e-9;
  };
  if (clear(q.release)) {
    out.found = true;
    return out;
  }
  Vector2d radial = q.release - q.reference.pose.translation();
  if (radial.norm() < 1e-9) radial = Vector2d::UnitX();
  radial.normalize();
  // The gap grows monotonically along a ray leaving a convex footprint: bisect for the shortest
  // shift in each direction (the reference's size bounds it).
  const double reach = q.reference.half.norm() + q.reference.radius + need + 1.0;
  double best = std::numeric_limits<double>::infinity();
  constexpr double kQuarter = std::numbers::pi / 2;
  for (double turn : {0.0, 0.3, -0.3, 0.6, -0.6, 0.9, -0.9, 1.2, -1.2, kQuarter, -kQuarter}) {
    const Vector2d u = Eigen::Rotation2Dd(turn) * radial;
    if (!clear(q.release + reach * u)) continue;
    double lo = 0, hi = reach;
    for (int i = 0; i < 50; ++i) {
      const double mid = 0.5 * (lo + hi);
      (clear(q.release + mid * u) ? hi : lo) = mid;
    }
    const Vector2d shift = hi * u;
    if (!supported(q.release + shift)) continue;
    // The first supported direction wins unless a later one is much shorter.
    if (hi < best - 0.02) {
      best = hi;
      out.found = true;
      out.shift = shift;
    }
  }
  if (!out.found) {
    out.reason = core::Format(
        "no set-down %.3f m clear of the reference within reach of (%.3f, %.3f) stays %.3f m "
        "inside the support",
        q.required_gap, q.release.x(), q.release.y(), q.object_radius);
  }
  return out;
}

}  // namespace saki::grounding

#include "sim/simulated_camera.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <numbers>

#include "core/error.h"

namespace saki::sim {
namespace {

// Points spread over an object, in its frame: its centre and points pulled 20 % in from its
// surface (a box's corners; a cylinder's rim at four bearings, top and bottom, which also lie in
// the wall of a ring such as a roll of tape).
std::vector<Eigen::Vector3d> ProbePoints(const scene::Geometry& g) {
  std::vector<Eigen::Vector3d> points{Eigen::Vector3d::Zero()};
  if (g.shape == scene::Shape::kCylinder) {
    const double r = 0.8 * g.size[0], h = 0.4 * g.size[1];
    for (int k = 0; k < 4; ++k) {
      const double a = 0.5 * std::numbers::pi * k + 0.25 * std::numbers::pi;
      for (const double z : {-h, h}) points.emplace_back(r * std::cos(a), r * std::sin(a), z);
    }
    return points;
  }
  const Eigen::Vector3d half = g.shape == scene::Shape::kSphere
                                   ? Eigen::Vector3d::Constant(g.size[0] / std::sqrt(3.0))
                                   : Eigen::Vector3d(g.size.head<3>() / 2);
  for (int c = 0; c < 8; ++c) {
    points.emplace_back(0.8 * half.x() * (c & 1 ? 1 : -1), 0.8 * half.y() * (c & 2 ? 1 : -1),
                        0.8 * half.z() * (c & 4 ? 1 : -1));
  }
  return points;
}

const char* Confused(const std::string& class_name, double u) {
  // Similar small objects a detector mixes up.
  if (class_name == "can") return u < 0.5 ? "cup" : "tape";
  if (class_name == "cup") return u < 0.5 ? "can" : "tape";
  if (class_name == "tape") return u < 0.5 ? "can" : "cup";
  return nullptr;
}

}  // namespace

SimulatedCamera::SimulatedCamera(const World& world, const TaskLayout& layout, std::uint64_t seed,
                                 const Options& options)
    : world_(world), layout_(layout), options_(options), rng_(seed) {
  camera_id_ = world.CameraId(options.camera);
  for (const TaskObject& o : layout.objects) body_ids_.push_back(world.BodyId(o.body));
  SAKI_THROW_UNLESS(options.rate > 0 && std::isfinite(options.rate),
                    "SimulatedCamera: rate must be positive");
  next_frame_ = world.time();
}

bool SimulatedCamera::Held(const TaskObject& object) const {
  return world_.Pinched(world_.BodyId(object.body));
}

bool SimulatedCamera::Visible(const TaskObject& object, double* fraction) const {
  if (fraction) *fraction = 0;
  const mjModel* m = world_.model();
  const mjData* d = world_.data();
  const int body = world_.BodyId(object.body);
  const Eigen::Vector3d cam(d->cam_xpos[3 * camera_id_], d->cam_xpos[3 * camera_id_ + 1],
                            d->cam_xpos[3 * camera_id_ + 2]);
  Eigen::Matrix3d R;  // MuJoCo camera frame: x right, y up, looking along −z
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = d->cam_xmat[9 * camera_id_ + 3 * r + c];
  }
  const core::SE3 X_WO = world_.BodyPose(body);
  const Eigen::Vector3d p_c = R.transpose() * (X_WO.translation() - cam);
  if (p_c.z() >= -0.05 || p_c.norm() > options_.max_range) return false;
  const robot::CameraIntrinsics& K = world_.robot().camera(options_.camera).intrinsics;
  if (!K.Contains(K.Project(Eigen::Vector3d(p_c.x(), -p_c.y(), -p_c.z())))) return false;
  if (Held(object)) return false;
  const std::vector<Eigen::Vector3d> probes = ProbePoints(object.geometry);
  int hits = 0;
  for (const Eigen::Vector3d& local : probes) {
    const Eigen::Vector3d target = X_WO * local;
    const Eigen::Vector3d ray = target - cam;
    int geom = -1;
    const int head = m->cam_bodyid[camera_id_];
    const mjtNum distance = mj_ray(m, d, cam.data(), ray.data(), nullptr, 1, head, &geom);
    if (distance >= 0 && geom >= 0 && m->geom_bodyid[geom] == body) ++hits;
  }
  const double f = static_cast<double>(hits) / static_cast<double>(probes.size());
  if (fraction) *fraction = f;
  return f >= options_.min_visible;
}

scene::Observation SimulatedCamera::Observe(const TaskObject& object) {
  const mjData* d = world_.data();
  const Eigen::Vector3d cam(d->cam_xpos[3 * camera_id_], d->cam_xpos[3 * camera_id_ + 1],
                            d->cam_xpos[3 * camera_id_ + 2]);
  const core::SE3 X_WO = world_.BodyPose(world_.BodyId(object.body));
  const Eigen::Vector3d ray = X_WO.translation() - cam;
  const double distance = ray.norm();
  const Eigen::Vector3d along = ray / distance;
  // A frame with the viewing ray as its first axis, for the anisotropic stereo noise.
  Eigen::Vector3d side = along.cross(Eigen::Vector3d::UnitZ());
  if (side.norm() < 1e-6) side = Eigen::Vector3d::UnitX();
  side.normalize();
  const Eigen::Vector3d up = side.cross(along);
  const double s_lat = options_.lateral_a + options_.lateral_b * distance;
  const double s_depth = options_.depth_c + options_.depth_e * distance * distance;
  std::normal_distribution<> normal(0.0, 1.0);
  Eigen::Vector3d p = X_WO.translation() +
                      along * (options_.depth_bias * distance * distance + s_depth * normal(rng_)) +
                      side * (s_lat * normal(rng_)) + up * (s_lat * normal(rng_));
  scene::Observation o;
  o.time = world_.time();
  o.source = options_.camera;
  o.class_name = object.class_name;
  o.geometry = object.geometry;
  o.distance = distance;
  Eigen::Matrix3d basis;
  basis << along, side, up;
  const Eigen::Matrix3d S =
      basis * Eigen::Vector3d(s_depth * s_depth, s_lat * s_lat, s_lat * s_lat).asDiagonal() *
      basis.transpose();
  o.covariance.setZero();
  o.covariance.topLeftCorner<3, 3>() = S;
  o.covariance(3, 3) = o.covariance(4, 4) = 0.02 * 0.02;  // upright objects: tilt well known
  // Heading: boxes show it (with noise); a cylinder's spin about its axis is unobservable.
  const Eigen::Vector3d x_axis = X_WO.rotation().matrix().col(0);
  double yaw = std::atan2(x_axis.y(), x_axis.x());
  if (object.geometry.shape == scene::Shape::kBox) {
    yaw += options_.yaw_sigma * normal(rng_);
    o.covariance(5, 5) = options_.yaw_sigma * options_.yaw_sigma;
  } else {
    yaw = 0;
    o.covariance(5, 5) = scene::kUnobservedVariance;
  }
  std::uniform_real_distribution<> unit(0.0, 1.0);
  if (unit(rng_) < options_.outlier_probability) {
    const double heading = 2 * std::numbers::pi * unit(rng_);
    p += options_.outlier_jump * Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
  }
  if (unit(rng_) < options_.confusion_probability) {
    if (const char* other = Confused(object.class_name, unit(rng_))) o.class_name = other;
  }
  o.pose = core::SE3(core::SO3::RotZ(yaw), p);
  return o;
}

std::vector<scene::Observation> SimulatedCamera::Poll() {
  std::vector<scene::Observation> out;
  if (world_.time() + 1e-9 < next_frame_) return out;
  next_frame_ = world_.time() + 1.0 / options_.rate;
  for (const TaskObject& object : layout_.objects) {
    if (object.observable && Visible(object)) out.push_back(Observe(object));
  }
  return out;
}

}  // namespace saki::sim

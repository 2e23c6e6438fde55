#include "execution/estimator.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"

namespace saki::execution {

using core::Format;
namespace {

double Yaw(const core::SE3& X) {
  const Eigen::Vector3d x = X.rotation().matrix().col(0);
  return std::atan2(x.y(), x.x());
}

double Wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

}  // namespace

const char* VerdictName(Verdict v) {
  switch (v) {
    case Verdict::kAccepted:
      return "accepted";
    case Verdict::kOutlier:
      return "outlier";
    case Verdict::kAmbiguous:
      return "ambiguous";
    case Verdict::kTentative:
      return "tentative";
    case Verdict::kConfirmed:
      return "confirmed";
    case Verdict::kIgnored:
      return "ignored";
  }
  return "?";
}

SceneEstimator::SceneEstimator(const EstimatorOptions& options) : options_(options) {}

void SceneEstimator::Attach(const std::string& id) {
  scene_.entity(id);  // throws if absent
  attached_[id] = true;
}

void SceneEstimator::Detach(const std::string& id) { attached_[id] = false; }

bool SceneEstimator::attached(const std::string& id) const {
  const auto it = attached_.find(id);
  return it != attached_.end() && it->second;
}

void SceneEstimator::SetAttachedPose(const std::string& id, const core::SE3& pose, double time) {
  const scene::Entity& e = scene_.entity(id);
  scene::ObservationRecord record{time, "kinematics", pose, true, "held: follows the gripper"};
  scene_.Update(id, pose, e.estimate.covariance, std::move(record));
  last_update_[id] = time;
}

Decision SceneEstimator::Ingest(const scene::Observation& o) {
  SAKI_THROW_UNLESS(o.pose.translation().allFinite() && o.covariance.allFinite(),
                    "SceneEstimator: observation of a " + o.class_name + " with non-finite values");
  // The nearest two estimates of the class.
  const scene::Entity* best = nullptr;
  const scene::Entity* second = nullptr;
  double d_best = INFINITY, d_second = INFINITY;
  for (const scene::Entity* e : scene_.OfClass(o.class_name)) {
    const double d = (e->estimate.pose.translation() - o.pose.translation()).norm();
    if (d < d_best) {
      second = best, d_second = d_best;
      best = e, d_best = d;
    } else if (d < d_second) {
      second = e, d_second = d;
    }
  }
  if (best == nullptr) return Track(o);
  if (attached(best->id)) return {Verdict::kIgnored, best->id, d_best};
  const double sigma = std::sqrt(
      (best->estimate.covariance.topLeftCorner<3, 3>() + o.covariance.topLeftCorner<3, 3>())
          .trace() /
      3.0);
  const double gate = std::max(options_.gate, 4 * sigma);
  if (d_best <= gate) {
    if (second != nullptr && d_second <= gate && d_second < options_.ambiguity_ratio * d_best) {
      const std::string note =
          "ambiguous: " + second->id + Format(" is also within the gate (%.3f m)", d_second);
      scene_.Record(best->id, {o.time, o.source, o.pose, false, note});
      return {Verdict::kAmbiguous, best->id, d_best};
    }
    Update(*best, o, d_best);
    return {Verdict::kAccepted, best->id, d_best};
  }
  if (d_best <= options_.outlier_radius) {
    const std::string id = best->id;  // Track may add an entity (and move the others)
    scene_.Record(
        id, {o.time, o.source, o.pose, false, Format("outlier: %.3f m from the estimate", d_best)});
    Track(o);  // a real move shows up again and again: it becomes a new entity
    return {Verdict::kOutlier, id, d_best};
  }
  return Track(o);
}

void SceneEstimator::Update(const scene::Entity& e, const scene::Observation& o, double distance) {
  const double dt = std::max(0.0, o.time - last_update_[e.id]);
  Eigen::Matrix3d P = e.estimate.covariance.topLeftCorner<3, 3>();
  P += Eigen::Matrix3d::Identity() * (options_.drift * options_.drift * dt);
  const Eigen::Matrix3d R = o.covariance.topLeftCorner<3, 3>();
  const Eigen::Matrix3d K = P * (P + R).inverse();
  const Eigen::Vector3d x =
      e.estimate.pose.translation() + K * (o.pose.translation() - e.estimate.pose.translation());
  scene::Matrix6d C = e.estimate.covariance;
  C.topLeftCorner<3, 3>() = (Eigen::Matrix3d::Identity() - K) * P;
  C.topRightCorner<3, 3>().setZero();
  C.bottomLeftCorner<3, 3>().setZero();
  double yaw = Yaw(e.estimate.pose);
  if (o.covariance(5, 5) < scene::kUnobservedVariance) {
    const double p = C(5, 5) + options_.drift * options_.drift * dt, r = o.covariance(5, 5);
    const double k = p / (p + r);
    yaw = Wrap(yaw + k * Wrap(Yaw(o.pose) - yaw));
    C(5, 5) = (1 - k) * p;
  }
  const core::SE3 pose(core::SO3::RotZ(yaw), x);
  scene_.Update(e.id, pose, C,
                {o.time, o.source, o.pose, true, Format("%.3f m from the estimate", distance)});
  last_update_[e.id] = o.time;
}

Decision SceneEstimator::Track(const scene::Observation& o) {
  // Expire stale tracks, then group the sighting with its class's nearest track.
  tentative_.erase(std::remove_if(tentative_.begin(), tentative_.end(),
                                  [&](const Tentative& t) {
                                    return o.time - t.last_time > options_.tentative_expiry;
                                  }),
                   tentative_.end());
  Tentative* track = nullptr;
  for (Tentative& t : tentative_) {
    if (t.class_name == o.class_name &&
        (t.last - o.pose.translation()).norm() <= options_.tentative_gate) {
      track = &t;
      break;
    }
  }
  if (track == nullptr) {
    tentative_.push_back({o.class_name, o.geometry, Eigen::Vector3d::Zero(), o.pose.translation(),
                          o.time, Yaw(o.pose), o.covariance, 0});
    track = &tentative_.back();
  }
  track->sum += o.pose.translation();
  track->last = o.pose.translation();
  track->last_time = o.time;
  track->yaw = Yaw(o.pose);
  track->covariance = o.covariance;
  ++track->count;
  if (track->count < options_.confirm) return {Verdict::kTentative, "", 0};
  // A new entity: "<class>_<n>".
  int n = 1;
  while (scene_.has(o.class_name + "_" + std::to_string(n))) ++n;
  scene::Entity e;
  e.id = o.class_name + "_" + std::to_string(n);
  e.class_name = o.class_name;
  e.geometry = track->geometry;
  e.estimate.pose = core::SE3(core::SO3::RotZ(track->yaw), track->sum / track->count);
  e.estimate.covariance = track->covariance;
  e.estimate.covariance.topLeftCorner<3, 3>() /= track->count;
  e.estimate.observations.push_back(
      {o.time, o.source, o.pose, true,
       "confirmed after " + std::to_string(track->count) + " sightings"});
  const std::string id = e.id;
  scene_.Add(std::move(e));
  last_update_[id] = o.time;
  *track = tentative_.back();
  tentative_.pop_back();
  return {Verdict::kConfirmed, id, 0};
}

}  // namespace saki::execution

#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "scene/observation.h"
#include "sim/task_world.h"
#include "sim/world.h"

namespace saki::sim {

/// The robot's head camera as an object detector over a task world (paper: the head camera's
/// observations drive the scene estimates).
///
/// At `rate` frames per second of the world's clock it reports each task object that is
///  - inside the camera's frustum (its centre projects into the image, nearer than `max_range`),
///  - not occluded: of rays cast from the camera to points spread over the object (its centre and
///    its bounding box's corners pulled in by 20 %), at least `min_visible` first hit the object,
///  - not held: an object touching fingers of both sides of a gripper moves with the gripper and
///    is not observed,
/// with the sensor model of a stereo camera whose baseline is slightly off: position noise
/// σ_lateral = a + b·d, σ_depth = c + e·d² along the viewing ray, and a depth bias of
/// `depth_bias`·d² (far views land several centimetres off; a closer view corrects them; the
/// stated covariance does not know the bias). Box objects report their yaw with noise;
/// cylinders report no rotation about their axis (unobservable variance). With probability
/// `outlier_probability` an observation jumps `outlier_jump` metres in a random horizontal
/// direction; with probability `confusion_probability` a can, cup or tape is reported as one of
/// the others. Seeded: the same world, seed and motion give the same observations.
class SimulatedCamera final : public scene::ObservationSource {
 public:
  struct Options {
    std::string camera = "head_left";
    double rate = 10.0;                           ///< [Hz]
    double max_range = 4.5;                       ///< [m]
    double min_visible = 0.4;                     ///< fraction of unoccluded rays
    double lateral_a = 0.002, lateral_b = 0.002;  ///< [m], [m/m]
    double depth_c = 0.002, depth_e = 0.003;      ///< [m], [1/m]
    double depth_bias = 0.006;                    ///< [1/m]: bias = depth_bias · d²
    double yaw_sigma = 0.03;                      ///< [rad] for box objects
    double outlier_probability = 0.02;
    double outlier_jump = 0.5;  ///< [m]
    double confusion_probability = 0.01;
  };

  SimulatedCamera(const World& world, const TaskLayout& layout, std::uint64_t seed,
                  const Options& options);
  SimulatedCamera(const World& world, const TaskLayout& layout, std::uint64_t seed)
      : SimulatedCamera(world, layout, seed, Options{}) {}

  std::vector<scene::Observation> Poll() override;

  /// Whether the object is visible now (frustum, range, occlusion, not held), and the fraction of
  /// its rays that hit it — for tests and diagnostics.
  bool Visible(const TaskObject& object, double* fraction = nullptr) const;
  /// Whether the object touches fingers of both sides of one gripper.
  bool Held(const TaskObject& object) const;

 private:
  scene::Observation Observe(const TaskObject& object);

  const World& world_;
  const TaskLayout& layout_;
  Options options_;
  std::mt19937_64 rng_;
  int camera_id_ = -1;
  std::vector<int> body_ids_;  // per layout object
  double next_frame_ = 0;
};

}  // namespace saki::sim

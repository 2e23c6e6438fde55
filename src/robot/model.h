#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/se2.h"
#include "core/se3.h"
#include "robot/camera.h"

struct mjModel_;  // MuJoCo's model; robot::Model reads it once, at construction

namespace saki::robot {

/// Which kind of MJCF element a frame belongs to.
enum class FrameKind { kBody, kSite, kCamera, kGeom };

/// Index of a kinematic frame in a Model.
struct FrameIndex {
  int value = -1;
  friend bool operator==(FrameIndex, FrameIndex) = default;
};

/// A 6×n Jacobian: rows 0–2 linear velocity of the frame origin, rows 3–5 angular velocity, both in
/// the world frame, with respect to configuration rates.
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// One arm of the robot, as the MJCF's <custom> section declares it.
struct ArmDescription {
  std::string name;                        ///< "left", "right"
  int first_index = 0;                     ///< index of the arm's first joint in z
  std::vector<std::string> joint_names;    ///< MJCF joint names, in chain order
  FrameIndex tcp;                          ///< the gripper's tool centre point (a site)
  std::vector<std::string> finger_joints;  ///< MJCF slide joints of the fingers
  double max_opening = 0;                  ///< [m] distance between the pads when fully open
  Eigen::VectorXd home;                    ///< [rad] rest posture of the arm joints
  /// [rad] posture while the other arm works alone (`saki:arm:<name>:stow`, default `home`):
  /// folded in over the chassis, clear of the furniture the robot drives up to and of the head
  /// cameras' view
  Eigen::VectorXd stow;
  int dof() const { return static_cast<int>(joint_names.size()); }
};

/// A collision geometry of the robot (an MJCF geom with contype or conaffinity set, on a body
/// that moves with z, or on a body that slides on one limited joint outside z against such a
/// body, as a gripper's finger does): what clearance costs approximate by spheres and boxes.
struct CollisionGeom {
  enum class Shape { kSphere, kCapsule, kCylinder, kBox, kOther };
  std::string name;  ///< the geom's name, or "<body>#<index>" when unnamed
  int geom = -1;     ///< its MuJoCo geom id
  FrameIndex body;   ///< the body it is fixed to (a FrameKind::kBody frame)
  std::string body_name;
  core::SE3 X_BG;  ///< geom frame in the body frame
  Shape shape = Shape::kOther;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  ///< MuJoCo's size: radius, half-length, ...
  /// A geom on a sliding body (a finger): its slide joint, and its travel from X_BG (the pose
  /// at the joint's reference position) along `slide_axis` (unit, in `body`'s frame) over
  /// [slide_min, slide_max] [m]: the joint's range less its reference. `body` is then the body
  /// the slide is mounted on. Empty: the geom is rigid to `body`.
  std::string slide_joint;
  Eigen::Vector3d slide_axis = Eigen::Vector3d::Zero();
  double slide_min = 0, slide_max = 0;
};

/// A camera on the robot: its frame (OpenCV convention) and intrinsics.
struct CameraDescription {
  std::string name;
  FrameIndex frame;  ///< pose X_WC with x right, y down, z forward
  double fovy = 0;   ///< [rad]
  CameraIntrinsics intrinsics;
};

/// Kinematics of a mobile manipulator, derived from a compiled MuJoCo model: forward kinematics and
/// Jacobians of every body, site, fixed camera and geom whose motion depends only on the whole-body
/// configuration
///
///   z = (x, y, yaw, q_arm0, q_arm1, ...)   [m, m, rad, rad...],  size nz()
///
/// with (x, y, yaw) the planar base pose X_WB and the arms in the order the MJCF lists them. The
/// model is immutable; Pose() and Jacobian() allocate nothing and may be called concurrently.
/// Frames that move with other joints (fingers, free objects) are known by name but refused with a
/// reason.
class Model {
 public:
  /// The longest kinematic chain supported (joints from the world to a frame).
  static constexpr int kMaxChainJoints = 24;

  /// Compiles an MJCF file with MuJoCo and builds the model. Throws saki::Error naming the file
  /// when MuJoCo rejects it or the <custom> description is missing or inconsistent.
  static Model LoadMjcf(const std::filesystem::path& file);

  /// Builds the model from a compiled MuJoCo model (robot alone, or a world that includes it).
  /// `source` names the model in error messages.
  static Model FromMjModel(const mjModel_& m, std::string source);

  /// Size of the whole-body configuration z.
  int nz() const { return static_cast<int>(config_names_.size()); }
  /// MJCF joint name of each entry of z.
  const std::vector<std::string>& config_names() const { return config_names_; }
  /// Index of a configuration entry by joint name; throws if absent.
  int config_index(std::string_view joint_name) const;

  /// Position bounds [m or rad]; ±infinity where the joint is unlimited (base x, y, yaw).
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  /// Velocity and acceleration limits (base entries are limits on the base-frame velocity).
  const Eigen::VectorXd& max_velocity() const { return max_velocity_; }
  const Eigen::VectorXd& max_acceleration() const { return max_acceleration_; }

  const std::vector<ArmDescription>& arms() const { return arms_; }
  /// Arm by name ("left"); throws if absent.
  const ArmDescription& arm(std::string_view name) const;
  const std::vector<CameraDescription>& cameras() const { return cameras_; }
  /// The robot's collision geometries (geoms that collide and move with z, and those that
  /// slide against such a body: CollisionGeom::slide_joint), in MJCF order.
  const std::vector<CollisionGeom>& collision_geoms() const { return collision_geoms_; }
  /// Camera by name; throws if absent.
  const CameraDescription& camera(std::string_view name) const;
  /// The names of the stereo pair (left, right), if the MJCF declares one.
  const std::array<std::string, 2>& stereo_pair() const { return stereo_pair_; }

  /// The home configuration: the arms at their declared rest postures, the base at `X_WB`.
  Eigen::VectorXd HomeConfiguration(const core::SE2& X_WB = {}) const;
  /// The base pose X_WB in z.
  static core::SE2 BasePose(const Eigen::Ref<const Eigen::VectorXd>& z) {
    return core::SE2(z[0], z[1], z[2]);
  }

  /// A frame by MJCF name and kind. Throws saki::Error if there is no such element, or if it
  /// moves with a joint outside z (the message names the joint).
  FrameIndex frame(std::string_view name, FrameKind kind = FrameKind::kSite) const;
  bool has_frame(std::string_view name, FrameKind kind = FrameKind::kSite) const;
  const std::string& frame_name(FrameIndex f) const { return frames_.at(f.value).name; }
  /// Indices into z the frame's pose depends on, in chain order (base first). These are the
  /// columns of the compact Jacobian.
  std::span<const int> frame_dofs(FrameIndex f) const { return frames_[f.value].dofs; }

  /// Pose X_WF of frame f at configuration z (size nz()).
  core::SE3 Pose(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z) const;
  /// Poses of several frames at one configuration into out[0 .. frames.size()). Each frame
  /// continues from the joints it shares with the frame listed before it, so frames listed along
  /// a chain (parent before child) cost little more than the last one. Allocates nothing.
  void Poses(std::span<const FrameIndex> frames, const Eigen::Ref<const Eigen::VectorXd>& z,
             core::SE3* out) const;

  /// Pose X_WF and the compact Jacobian J (6 × frame_dofs(f).size()) at z.
  void PoseAndJacobian(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z, core::SE3* X_WF,
                       Eigen::Ref<Jacobian> J) const;

  /// The full Jacobian J (6 × nz()) of frame f at z; columns of entries the frame does not depend
  /// on are zero.
  void FullJacobian(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z,
                    Eigen::Ref<Jacobian> J) const;

  /// A name for error messages (the MJCF path).
  const std::string& source() const { return source_; }

 private:
  enum class JointKind : std::uint8_t { kNone, kHinge, kSlide };
  enum class AxisKind : std::uint8_t { kX, kY, kZ, kGeneral };

  // One step of a chain: an optional fixed offset from the previous frame, then an optional joint.
  struct Step {
    Eigen::Matrix3d R_offset = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p_offset = Eigen::Vector3d::Zero();
    bool has_offset = false;
    JointKind joint = JointKind::kNone;
    AxisKind axis_kind = AxisKind::kGeneral;
    double axis_sign = 1.0;                            // for coordinate axes: +1 or −1
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit, in the step's frame
    Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // joint position in the step's frame
    bool anchor_is_origin = true;
    int z_index = -1;
    double q0 = 0;  // MuJoCo qpos0: the joint displacement is z[z_index] − q0
  };

  struct Frame {
    std::string name;
    FrameKind kind = FrameKind::kSite;
    std::vector<Step> steps;
    Eigen::Matrix3d R_tail = Eigen::Matrix3d::Identity();  // frame offset in its body
    Eigen::Vector3d p_tail = Eigen::Vector3d::Zero();
    std::vector<int> dofs;  // z index of each joint step, in order
    std::string refusal;    // non-empty: why this frame has no kinematics here
  };

  Model() = default;
  const Frame& CheckedFrame(FrameIndex f) const;
  // One step of a chain applied to (R, p); with axis/anchor, also the joint's world axis and
  // anchor.
  void ApplyStep(const Step& step, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Matrix3d& R,
                 Eigen::Vector3d& p, Eigen::Vector3d* axis, Eigen::Vector3d* anchor) const;
  // Forward kinematics; when axes/anchors are given, also the world axis and anchor of each joint.
  void Forward(const Frame& frame, const Eigen::Ref<const Eigen::VectorXd>& z, Eigen::Matrix3d* R,
               Eigen::Vector3d* p, Eigen::Vector3d* axes, Eigen::Vector3d* anchors) const;

  std::string source_;
  std::vector<std::string> config_names_;
  Eigen::VectorXd lower_, upper_, max_velocity_, max_acceleration_;
  std::vector<ArmDescription> arms_;
  std::vector<CameraDescription> cameras_;
  std::vector<CollisionGeom> collision_geoms_;
  std::array<std::string, 2> stereo_pair_;
  std::vector<Frame> frames_;
};

}  // namespace saki::robot

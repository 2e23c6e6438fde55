#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "assembly/assembly.h"
#include "core/json.h"
#include "skill/asset.h"

/// Grounded targets: what the whole-body stage imitates (`*.targets.json`, format
/// "saki.targets.v1"). Everything is in the world frame of the scene.
namespace saki::grounding {

/// Which orientation components a target constrains.
enum class Constrained { kNone, kAxis, kFull };

/// The TCP target of one arm at one sample.
struct ArmTarget {
  skill::ArmChoice arm = skill::ArmChoice::kLeft;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] TCP origin
  Constrained constrained = Constrained::kNone;
  std::optional<Eigen::Quaterniond> orientation;  ///< R_WE, when full
  /// For an axis constraint: the TCP-frame direction that must point along `axis_world`.
  std::optional<Eigen::Vector3d> axis_in_tcp, axis_world;
  bool gripper_closed = true;
};

/// One sample of an invocation's targets, along its progress s.
struct TargetSample {
  double s = 0;
  double t_source = 0;  ///< [s] the demonstration's time of the reference sample it came from
  int phase = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] object frame origin
  Constrained constrained = Constrained::kNone;
  std::optional<Eigen::Vector3d> axis;            ///< world direction of the object axis
  std::optional<Eigen::Quaterniond> orientation;  ///< R_WO, when full
  std::vector<ArmTarget> tcp;                     ///< per arm involved
};

struct ScheduleEvent {
  skill::ContactEventKind kind = skill::ContactEventKind::kAttach;
  std::string role;
  skill::ArmChoice arm = skill::ArmChoice::kLeft;
  double s = 0;
};

struct PhaseMark {
  std::string name;
  double s_begin = 0, s_end = 0;
  skill::MotionRule rule = skill::MotionRule::kProtected;
};

enum class TargetKind { kRigidTransport, kWiping, kArticulated };

struct Anchors {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  ///< p*(0): the manipulated object now
  Eigen::Vector3d g = Eigen::Vector3d::Zero();  ///< p*(1): the release anchor
};

/// The targets of one invocation.
struct InvocationTargets {
  std::string invocation;
  std::string asset;
  TargetKind kind = TargetKind::kRigidTransport;
  std::vector<assembly::Binding> bindings;
  skill::ArmChoice arm = skill::ArmChoice::kLeft;
  std::optional<skill::ArmChoice> supporting_arm;
  Anchors anchors;
  double s_lift_end = 0, s_interaction_start = 0;
  Eigen::Vector3d grasp_approach = Eigen::Vector3d::UnitX();  ///< TCP approach, world, at s = 0
  /// The prepared attachment: the TCP in the object frame (ᴱT_O is its inverse), and the object
  /// axis (object frame) that `axis` targets refer to. The whole-body stage forms object point
  /// residuals from them.
  core::SE3 grasp_X_OE;
  Eigen::Vector3d object_axis = Eigen::Vector3d::UnitZ();
  std::vector<PhaseMark> phases;
  std::vector<TargetSample> samples;  ///< s from exactly 0 to exactly 1
  std::vector<ScheduleEvent> schedule;
  skill::GripperIntent terminal_gripper = skill::GripperIntent::kRelease;
  /// The (entity, revision) pairs of the scene estimates these targets were compiled from.
  std::vector<std::pair<std::string, int>> consumed;
  bool horizontal_correction_only = true;
  /// The release sets the object down beside its reference on a support (a cup beside the tray
  /// it poured into), rather than into or onto the reference: the gripper then backs off along
  /// its approach before it lifts, so that it does not drag the object up.
  bool set_down = false;
};

struct Targets {
  std::string format;
  std::vector<InvocationTargets> invocations;
};

inline constexpr const char* kTargetsFormat = "saki.targets.v1";

std::vector<core::json::Problem> CheckTargets(const Targets& targets);
Targets ReadTargets(const core::json::Document& doc);
Targets LoadTargets(const std::filesystem::path& file);
void SaveTargets(const std::filesystem::path& file, const Targets& targets);
std::string TargetsSchema();

}  // namespace saki::grounding

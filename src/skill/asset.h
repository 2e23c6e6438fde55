#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/json.h"
#include "core/se3.h"
#include "perception/track.h"

/// The object-task skill asset (paper §Video-Derived Skill Assets) and the proposal a proposer
/// makes for it. Everything later stages consume about a demonstrated interaction is here.
namespace saki::skill {

enum class RoleKind { kManipulated, kReference, kSupporting };
enum class MotionRule { kProtected, kAdjustable };
enum class InterpolationLaw { kLinear, kPchip };
enum class PermittedChange { kPath, kTiming, kApproach, kCameraHeading, kDestinationHeight };
enum class ContactEventKind { kAttach, kRelease, kSupportBegin, kSupportEnd };
enum class ArmChoice { kAny, kLeft, kRight };
/// "left", "right" or "any": the robot description's arm names (robot::ArmDescription::name).
const char* ArmName(ArmChoice arm);
enum class Predicate { kIn, kOn, kWiped, kPoured, kOpen, kPlaced };
enum class GripperIntent { kRelease, kHold };
enum class AcceptanceStatus { kAccepted, kRejected };

/// A participant of the interaction and the entity classes it may bind to.
struct Role {
  std::string name;  ///< e.g. "object", "container"
  RoleKind kind = RoleKind::kManipulated;
  std::vector<std::string> classes;          ///< entity classes the role may bind to
  std::optional<std::string> source_entity;  ///< its id in the source track (object or entity)
};

/// A control point of an adjustable segment: the position the regenerated path passes through at
/// the time of source sample `sample`.
struct ControlPoint {
  int sample = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

/// How a phase's positions are made: kept from the source, or regenerated through control points.
struct Motion {
  MotionRule rule = MotionRule::kProtected;
  std::optional<InterpolationLaw> law;                      ///< adjustable only
  std::optional<std::vector<ControlPoint>> control_points;  ///< adjustable only; include both ends
  std::optional<double> max_deviation;  ///< [m] adjustable only: largest permitted change
};

/// Clearance of at least `height` above the manipulated object's starting support.
struct Clearance {
  double height = 0;  ///< [m] above the object's rest height at attach
};

/// A contact requirement: the tool face stays `offset` from the reference surface along its normal.
struct ContactOffset {
  std::string face;          ///< contact face of the object model (e.g. "felt")
  std::string surface_role;  ///< role whose surface is contacted (e.g. the board)
  double offset = 0;         ///< [m] signed distance of the face from the surface along its normal
  double tolerance = 0.005;  ///< [m]
};

struct Requirements {
  bool hold_orientation = false;           ///< keep the orientation of the phase's first sample
  double orientation_tolerance = 0.26;     ///< [rad] for hold_orientation
  bool follow_source_orientation = false;  ///< retain the observed orientation sample by sample
  std::optional<Clearance> clearance;
  std::optional<ContactOffset> contact_offset;
};

/// One phase of the interaction, over source samples first_sample..last_sample (inclusive).
/// Consecutive phases share their junction sample.
struct Phase {
  std::string name;  ///< "lift", "transfer", "final_interaction", "pour", "wipe", ...
  int first_sample = 0;
  int last_sample = 0;
  Motion motion;
  Requirements requirements;
  std::vector<PermittedChange> permitted_changes;
};

struct ContactEvent {
  ContactEventKind kind = ContactEventKind::kAttach;
  std::string role;  ///< the role the event concerns
  ArmChoice arm = ArmChoice::kAny;
  int sample = 0;  ///< source sample at which it happens
};

/// An outcome the skill achieves, over role names: in(object, container), wiped(board), ...
struct Effect {
  Predicate predicate = Predicate::kIn;
  std::vector<std::string> arguments;
};

/// Which samples delimit adaptation (as sample indices in a proposal).
struct AdaptationProposal {
  int lift_end_sample = 0;           ///< s_L
  int interaction_start_sample = 0;  ///< s_I
  std::string start_anchor;          ///< role anchoring p*(0) (the manipulated object)
  std::string goal_anchor;           ///< role anchoring p*(1) (the destination)
  bool online_correction_horizontal_only = true;
};

/// Where a supporting arm holds the supporting entity (bimanual skills).
struct SupportGrasp {
  std::string role;  ///< the supporting role
  core::SE3 X_SE;    ///< TCP pose in the supporting entity's frame
};

/// What a proposer proposes (`*.proposal.json`, format "saki.proposal.v1").
struct Proposal {
  std::string format;
  std::string task;
  std::string object_class;  ///< object model of the manipulated object
  std::string grasp;         ///< name of the object model's grasp to use
  std::vector<Role> roles;
  int transport_first_sample = 0;  ///< attach: rigid transport starts
  int transport_last_sample = 0;   ///< motion stops before release: rigid transport ends
  std::vector<Phase> phases;       ///< covering transport_first..transport_last
  std::vector<ContactEvent> contact_events;
  AdaptationProposal adaptation;
  std::vector<Effect> effects;
  GripperIntent terminal_gripper = GripperIntent::kRelease;
  std::optional<SupportGrasp> support;  ///< bimanual skills: the supporting arm's grasp, or none
  std::string notes;                    ///< the proposer's reasoning, kept for review
};

/// A sample of the prepared reference: the object pose target along progress s ∈ [0, 1].
struct ReferenceSample {
  double s = 0;  ///< task progress, (t − t_first) / (t_last − t_first) over rigid transport
  double t = 0;  ///< [s] source time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< [m] object frame origin, source world
  perception::RotationObserved rotation = perception::RotationObserved::kNone;
  std::optional<Eigen::Vector3d> axis;            ///< when observed
  std::optional<Eigen::Quaterniond> orientation;  ///< when fully observed
  std::optional<int> source_sample;  ///< the source sample kept as is (protected), or null
  int phase = 0;                     ///< index of the phase it belongs to
};

/// The check of one requirement in one phase.
struct RequirementCheck {
  std::string name;  ///< "clearance", "hold_orientation", "contact_offset", ...
  bool passed = false;
  double value = 0;  ///< measured value
  double limit = 0;  ///< what it had to meet
};

/// The assessment of one phase (segment) of the candidate.
struct Assessment {
  std::string phase;
  double max_deviation = 0;                     ///< [m] candidate vs source positions
  double rms_deviation = 0;                     ///< [m]
  std::optional<double> junction_position_gap;  ///< [m] with the previous phase, at the junction
  std::optional<double> junction_velocity_gap;  ///< [m/s] where either side is PCHIP
  std::vector<RequirementCheck> requirements;
  bool passed = false;
  std::vector<std::string> notes;
};

struct Acceptance {
  AcceptanceStatus status = AcceptanceStatus::kRejected;
  std::vector<std::string> reasons;  ///< why rejected (empty when accepted)
  std::string tool;                  ///< the program that decided, with its version
};

struct Adaptation {
  double s_lift_end = 0;           ///< s_L
  double s_interaction_start = 0;  ///< s_I
  std::string start_anchor;
  std::string goal_anchor;
  bool online_correction_horizontal_only = true;
};

/// Base and arm configuration saved for the whole-body solver's warm start.
struct Initialisation {
  std::string arm;                                           ///< the arm that executes the skill
  Eigen::Vector3d base_in_object = Eigen::Vector3d::Zero();  ///< (x, y, yaw) relative to the start
  Eigen::VectorXd arm_joints;                                ///< [rad]
};

/// The accepted (or rejected) object-task asset (`*.skill.json`, format "saki.skill.v1").
struct SkillAsset {
  std::string format;
  std::string id;
  std::string task;
  std::string proposer;                  ///< which proposer made the proposal
  perception::ObjectTrack source_track;  ///< kept whole
  std::string object_class;
  std::vector<Role> roles;
  int transport_first_sample = 0;
  int transport_last_sample = 0;
  std::vector<Phase> phases;
  std::vector<ContactEvent> contact_events;
  Adaptation adaptation;
  std::string grasp_name;
  core::SE3 grasp_X_OE;  ///< the prepared grasp: TCP in the object frame
  Eigen::Vector3d grasp_approach = Eigen::Vector3d::UnitX();
  std::optional<SupportGrasp> support;  ///< bimanual skills: the supporting arm's grasp
  std::vector<Effect> effects;
  GripperIntent terminal_gripper = GripperIntent::kRelease;
  std::vector<ReferenceSample> reference;
  std::vector<Assessment> assessments;
  Acceptance acceptance;
  std::optional<Initialisation> initialisation;
  std::string notes;

  bool accepted() const { return acceptance.status == AcceptanceStatus::kAccepted; }
  const Role& role(std::string_view name) const;  ///< throws if absent
  /// Progress s of a source sample inside the transport interval.
  double ProgressOf(int sample) const;
};

inline constexpr const char* kSkillFormat = "saki.skill.v1";
inline constexpr const char* kProposalFormat = "saki.proposal.v1";

/// Problems with a proposal's meaning against its track: phases ordered, contiguous and covering
/// the transport interval, sample ranges inside the track, 0 ≤ s_L < s_I ≤ 1, roles used by events,
/// effects and anchors exist, control points inside their phase and including its ends.
std::vector<core::json::Problem> CheckProposal(const Proposal& proposal,
                                               const perception::ObjectTrack& track);
/// Problems with an asset's meaning: those of its proposal part, plus an assessment per phase,
/// reference samples covering s ∈ [0, 1], and an acceptance consistent with the assessments.
std::vector<core::json::Problem> CheckSkillAsset(const SkillAsset& asset);

Proposal ReadProposal(const core::json::Document& doc);    ///< shape only; records problems
Proposal LoadProposal(const std::filesystem::path& file);  ///< shape only; throws FileError
void SaveProposal(const std::filesystem::path& file, const Proposal& proposal);
/// Parses a proposal from JSON text (e.g. an external proposer's output); `label` names it.
Proposal ParseProposal(std::string_view text, const std::string& label);
std::string ProposalToJson(const Proposal& proposal);

SkillAsset ReadSkillAsset(const core::json::Document& doc);    ///< shape and meaning; records
SkillAsset LoadSkillAsset(const std::filesystem::path& file);  ///< throws FileError
/// Loads an asset and refuses it unless it was accepted (for every stage that invokes skills).
SkillAsset LoadAcceptedSkillAsset(const std::filesystem::path& file);
void SaveSkillAsset(const std::filesystem::path& file, const SkillAsset& asset);

std::string SkillAssetSchema();
std::string ProposalSchema();

}  // namespace saki::skill

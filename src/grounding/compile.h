#pragma once

#include <map>
#include <string>
#include <string_view>

#include <Eigen/Core>

#include "assembly/assembly.h"
#include "grounding/correction.h"
#include "grounding/targets.h"
#include "scene/scene.h"
#include "skill/asset.h"
#include "skill/object_model.h"

/// Target compilation (paper §Bind roles to the scene): an invocation's accepted reference, the
/// scene estimates of its bound entities and the prepared grasp become object and TCP targets along
/// progress s, with the contact schedule.
namespace saki::grounding {

/// How object targets are made from a skill (paper: the reference-preparation ablation and the
/// DITTO-adapted baseline); everything downstream is the same.
enum class ReferenceMode {
  kPrepared,  ///< the accepted asset's prepared reference with endpoint correction (SAKI)
  kDirect,    ///< the reconstructed track's raw samples with the same endpoint correction
  kDitto,     ///< the raw track moved rigidly: its start onto the object, turned toward g
};
const char* ReferenceModeName(ReferenceMode mode);
/// "prepared", "direct" or "ditto"; throws saki::Error naming the accepted values otherwise.
ReferenceMode ParseReferenceMode(std::string_view name);

struct GroundingOptions {
  /// Rigid transports only: kDirect and kDitto are refused for wiping and articulated skills.
  ReferenceMode reference = ReferenceMode::kPrepared;
  /// Where the robot's base is (world x, y): a rotationally symmetric object's unobserved spin is
  /// chosen so that the grasp approaches from this side.
  Eigen::Vector2d robot_position = Eigen::Vector2d::Zero();
  /// Distance [m] between the rows of wiping strokes, as a fraction of the tool's width.
  double stroke_overlap = 0.8;
};

/// Compiles one invocation against the scene:
///  - rigid transport (can, tape, pouring): the endpoint correction p*(s) = a + B(p̄(s) − p̄(0)) +
///    w(s)Δ, with a the object's estimate and g placed so that the final interaction begins where
///    the demonstration's began relative to the reference entity, turned with the layout
///    (InteractionPreservingLayout), at the demonstrated height above its opening or top;
///    orientation observations turned by B's rotation (a pour tilts toward the new vessel and
///    returns upright), full orientations blended from where the object starts to that by w(s);
///  - wiping: lift and transfer as above, ending where engagement starts; engagement along the
///    board normal, strokes covering the bound region with the felt face on the board at the
///    prepared contact offset, withdrawal along the normal;
///  - articulated (open): the handle's demonstrated opening angle, scaled to the door's open stop,
///    about the bound entity's hinge at the handle's radius.
/// TCP targets follow from the prepared grasp; a supporting arm keeps its support grasp with the
/// gripper closed from support begin to support end. Throws saki::Error naming the invocation on
/// a missing binding, entity, object model, region or hinge, on a degenerate layout, or on an
/// inadmissible transfer interval.
InvocationTargets CompileInvocation(const assembly::Invocation& invocation,
                                    const skill::SkillAsset& asset, const scene::Scene& scene,
                                    const std::map<std::string, skill::ObjectModel>& objects,
                                    const GroundingOptions& options = {});

/// Compiles every invocation of a sequence (assets loaded, accepted only, from their files).
Targets CompileSequence(const assembly::Sequence& sequence, const scene::Scene& scene,
                        const std::map<std::string, skill::ObjectModel>& objects,
                        const GroundingOptions& options = {});

/// What an online correction did.
struct RetargetResult {
  InvocationTargets targets;
  int changed_samples = 0;
  bool inside_final_interaction = false;  ///< s_b was already past s_I (see RetargetWeight)
};

/// Online correction (grounding::Retarget): a horizontal shift δ of the destination estimate,
/// given the progress s_b of the continuation boundary, changes only targets after s_b — by
/// RetargetWeight(s)·δ on object and TCP positions; heights and orientations unchanged; the anchor
/// g moves by δ.
RetargetResult Retarget(const InvocationTargets& targets, double s_b, const Eigen::Vector2d& delta);

}  // namespace saki::grounding

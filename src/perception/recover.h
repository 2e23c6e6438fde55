#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "perception/demonstration.h"
#include "perception/stereo.h"
#include "perception/track.h"

/// Object motion from a stereo demonstration (paper §Recover object motion): depth per frame
/// (built-in SGBM restricted to the masked regions, or the folder's imported disparity), the
/// object's cloud from its mask (hand pixels and outliers removed), registered in the world by
/// the camera pose, and a fit of the object's primitive shape — so the position is the object
/// frame's origin, not the centroid of the visible surface. docs/perception.md.
namespace saki::perception {

/// The manipulated object's primitive (from its object model, assets/objects/<class>.object.json).
struct ObjectShape {
  enum class Kind { kCylinder, kBox };
  Kind kind = Kind::kCylinder;
  /// cylinder: (radius, height, unused); box: full extents along the object axes [m]
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  /// [m] cylinders: > 0 for a tube or an open vessel (its wall's inner radius)
  double inner_radius = 0;
  /// [m] a hollow cylinder's bottom (0: open at both ends, a roll of tape)
  double bottom_thickness = 0;
  /// A box: the outward normal (object frame) of its contact face — the object model's first
  /// contact surface, an eraser's felt — which touches a plate the object is pressed on
  /// (RecoverOptions::flush_on_plates); none: whichever face the fit turned toward the plate.
  std::optional<Eigen::Vector3d> contact_normal;
};

struct RecoverOptions {
  std::string object_id;     ///< masks/<object_id>/ holds its masks
  std::string object_class;  ///< empty: ClassOfId(object_id)
  ObjectShape shape;
  StereoOptions stereo;
  /// Static entities to register (masks/<id>/); empty: every masks/ folder but the object's.
  std::vector<std::string> entity_ids;
  bool use_imported_disparity = true;  ///< use disparity/ when the folder has it
  /// After the frame-by-frame pass, every frame is fitted once more from the next frame's
  /// estimate, last frame first, and a fit that differs from the frame's others joins them for
  /// the track's path (docs/perception.md, step 7). false: the forward pass alone.
  bool backward_pass = true;
  /// [MB] what the backward pass keeps of the frames (their depth around the object, the
  /// outline's distances, the points: 0.1-0.6 MB a frame at 640 x 480) before it runs over those
  /// kept so far and lets them go: a longer recording is passed over in pieces, each chain
  /// starting again at a piece's end. At most this much is held.
  double backward_pass_memory_mb = 256;
  /// Where the rotation prior holds a frame's best fit against its data (a fast turn), the
  /// frame is fitted again without the prior from the last estimate turned 45 deg about each of
  /// the object's axes; a fit the data prefers by far joins the frame's candidates
  /// (docs/perception.md, step 4). false: the prior's fits alone.
  bool turned_starts = true;
  /// After the first measured frame the built-in stereo searches 64 disparities around the
  /// object's last disparity instead of the whole range (false: always the whole range)
  bool adaptive_search = true;
  int mask_erosion = 2;  ///< [px] object masks shrink by this (boundary pixels mix depths)
  int hand_margin = 5;   ///< [px] hand masks grow by this before they are removed (stereo
                         ///< carries the nearer hand's depth a few pixels onto the object)
  /// [px] a step of more than this between adjacent disparities is a depth discontinuity:
  /// the pixels within depth_step_margin of it give no points (block matching carries the
  /// nearer side's depth across it). 0: no such filter.
  double depth_step = 1.0;
  int depth_step_margin = 3;  ///< [px]
  int min_points = 30;        ///< fewer surviving points: the frame is not measured
  int max_fit_points = 400;   ///< points used by the shape fit (evenly subsampled)
  /// [m] a fit whose robust RMS distance to the shape exceeds this is rejected (not measured)
  double max_fit_rms = 0.012;
  /// A frame whose points with depth cover less than this fraction of the object's largest
  /// unoccluded outline is not measured (a sliver behind a hand or a bin wall fits many poses)
  double min_visible_fraction = 0.06;
  /// [s] measured cylinder axes are averaged over ±this (0: raw per-frame fits)
  double smoothing_window = 0.1;
  bool smooth_positions = false;  ///< positions too (a local straight-line fit over the window)
  int entity_frames = 8;          ///< frames (spread over the demonstration) pooled per entity
  /// Entities of these classes (ClassOfId of their mask folder's name) are solid: the object's
  /// fits may not sink into them (a table it lies on; an upright box is solid from its top to
  /// the floor, a plate is its fitted box). Open containers (bin, basket, tray) are not: the
  /// object goes inside. "board" is not a default: measured on the wiping recordings it moved
  /// one seed's eraser from 20 to 32 degrees (docs/perception.md, step 4).
  std::vector<std::string> solid_classes = {"table"};
  /// Until the hand first touches the object, and after it has let go for good, the object
  /// rests: those frames get one pose, the mean of their fits, and an object that then lies
  /// within 2 cm of a solid entity's horizontal top stands on it (docs/perception.md, step 9).
  /// false: every frame keeps its own fit.
  bool resting_contact = true;
  /// A box whose face turned most toward a plate entity (a board on a wall) lies within 1 cm of
  /// its surface and within 0.35 rad of parallel to it is pressed on it: turned flush, its face
  /// on the surface (docs/perception.md, step 9); when that turns another face than the box's
  /// contact face onto the plate, the turn is carried to the measured frames next to it that
  /// followed the same fit. false: left as fitted.
  bool flush_on_plates = true;
  /// A measured frame's object that, turned level (a box on its face most downward, a cylinder
  /// upright or on its side, within 0.35 rad), lies within 1 cm of a solid entity's horizontal
  /// top stands on it: turned level about its centre (docs/perception.md, step 9). Under the
  /// approaching hand the fits of an object still on the table tilt with the depth's noise.
  /// false: left as fitted.
  bool level_on_supports = true;
};

/// A set-down (RecoverOptions::resting_contact, docs/perception.md step 9): an object set down,
/// not dropped, stays where it rests afterwards from its arrival until the hand lets go, but its
/// fits while the hand still holds it are off by what the hand hides (a held cup's rim is under
/// the fingers: its fits read up to 7 mm high; its resting pose after the release does not).
/// The stay: the measured frames before the rest that follows the release, walking back, up to
/// two in a row 1 cm or more from the rest position; they get the rest pose. The measured
/// frames before the stay are shifted by the stay's median offset onto the rest: all of it 1 cm
/// from the rest, fading to none 5 cm away (the arrival stays smooth, the approach is left
/// alone). Not a set-down (nothing changes) when fewer than 3 frames of the stay are touched by
/// the hand: the object fell or slid there after the release. The arriving frames keep their
/// fitted rotations.
struct SetDown {
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< [m] the stay's median offset onto rest
  int stay = 0;     ///< frames set onto the rest; 0: not a set-down
  int shifted = 0;  ///< arriving frames before the stay, shifted
};

/// An interval in which the object rests (RecoverOptions::resting_contact).
struct RestingSpan {
  double begin = 0, end = 0;  ///< [s] its first and last measured frame
  int frames = 0;             ///< measured frames whose points were pooled
  std::string support;        ///< the solid entity it stands on; empty: none found
  SetDown set_down;           ///< after the release: what SetDownOntoRest did before the span
};

/// What happened in one frame.
struct FrameReport {
  int frame = 0;
  double t = 0;
  int mask_pixels = 0;  ///< after hand removal and erosion
  int points = 0;       ///< with a valid disparity, after outlier removal
  double fit_rms = 0;   ///< [m]
  bool measured = false;
  std::string why_not;  ///< when not measured: "no mask file", "empty mask", "12 points", ...
};

/// A box's hold by the hand (docs/perception.md, step 7): where the hand's points near it lie
/// in its frame (the unit mean of those within 12 cm of its centre), measured in the hand's last
/// touches before it lifts the resting box, at the rest's pose (or, when the hand came down and
/// lifted at once, in the lift's first frames; or at the end, in the touches before the rest
/// after the release). Fits that turn the held box against it (the points a hand leaves visible
/// of a box rolled a quarter turn fit as well, but put the hand on another side) cost more on the
/// track's path. Needs the hand's masks; none for a cylinder (its spin is unobservable).
struct HandHold {
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  ///< unit, in the object's frame
  int reference_frames = 0;                             ///< touched frames it was measured in
  int frames_checked = 0;                               ///< frames whose candidate fits it weighed
  int frames_changed = 0;                               ///< frames whose chosen fit it changed
};

/// The backward pass (RecoverOptions::backward_pass, docs/perception.md step 7): the frames
/// fitted again from the next frame's estimate, last frame first.
struct BackwardPass {
  int frames_fitted = 0;  ///< frames whose backward fit passed the frame's checks
  int added = 0;          ///< of those, fits distinct from the frame's forward ones: candidates
  int chosen = 0;         ///< of those, chosen by the track's path
  int pieces = 0;         ///< runs over the frames kept (more than one: backward_pass_memory_mb)
};

/// Turned starts (RecoverOptions::turned_starts, docs/perception.md step 4).
struct TurnedStarts {
  int frames_strained = 0;  ///< frames whose best fit the rotation prior held against the data
  int added = 0;            ///< fits from the turned starts that joined those frames' candidates
  int chosen = 0;           ///< of those, chosen by the track's path
};

/// Pressed on a plate (RecoverOptions::flush_on_plates, docs/perception.md step 9).
struct PressedOnPlate {
  int flush = 0;           ///< measured frames turned flush on a plate
  int contact_turned = 0;  ///< of those, turned onto the contact face (another face was on it)
  int carried = 0;  ///< measured frames next to those, turned by the same turn in the object's
                    ///< frame (their fits followed the one turned; they were not on the plate)
};

/// Standing on a support (RecoverOptions::level_on_supports, docs/perception.md step 9).
struct LevelledOnSupport {
  int frames = 0;          ///< measured frames turned level on a solid's top (not level before)
  double max_turn = 0;     ///< [rad] the largest of those turns
  double median_turn = 0;  ///< [rad]
};

struct Recovery {
  ObjectTrack track;
  std::vector<FrameReport> frames;
  /// [s] the rigid-transport interval: from the first frame the object has moved
  /// kMovedDistance (1 cm) in the hand to the last frame before the hand lets go (hand masks
  /// needed for the end; without them, to the last measured frame).
  std::optional<std::pair<double, double>> transport;
  std::vector<RestingSpan> resting;  ///< before the pick-up and after the release, when found
  std::optional<HandHold> hold;      ///< a box's, when the hand's masks let it be measured
  BackwardPass backward;
  TurnedStarts turned;
  PressedOnPlate pressed;
  LevelledOnSupport levelled;
  double read_seconds = 0;   ///< wall time waiting for image files to decode
  double depth_seconds = 0;  ///< wall time in stereo matching (or reading imported disparity)
  double fit_seconds = 0;    ///< wall time in everything else (masks, clouds, fits, entities)
};

/// Recovers the object's track. Frames without a usable observation are bridged linearly and
/// flagged `measured: false` (rotation "none"); frames before the first and after the last
/// measured one are left out. Entities come from their masks pooled over several frames: an
/// upright box (footprint as the minimum-area rectangle, yaw in (−45°, 45°]) or, for a vertical
/// plane (a board on a wall), a plate whose z axis faces the camera (thickness unobservable:
/// 2 cm). Throws saki::Error for a bad folder: images of the wrong size, a mask folder that is
/// missing or holds no non-empty mask, an unreadable disparity file, an invalid shape.
Recovery Recover(const Demonstration& demo, const RecoverOptions& options);

/// The primitive fitted to world points (robust Levenberg–Marquardt on the signed distance to
/// its surface, as Recover does per frame) from `start` = X_WO; `rms` [m] of the inliers.
/// Exposed for tests and tools.
core::SE3 FitShape(const ObjectShape& shape, const std::vector<Eigen::Vector3d>& points,
                   const core::SE3& start, double* rms = nullptr);

/// Moves a set-down's frames (SetDown) before `rest_first`, the first frame of the rest after
/// the release (its pose is the rest's), onto that pose; `touched[k]`: the hand touches the
/// object in frame k. Throws saki::Error when the sizes do not match. Exposed for tests.
SetDown SetDownOntoRest(std::vector<TrackFrame>& frames, const std::vector<bool>& touched,
                        std::size_t rest_first);

/// Turns the measured frames of a box pressed on a plate entity (a board on a wall) flush on it
/// (RecoverOptions::flush_on_plates, docs/perception.md step 9); where that turns the shape's
/// contact face onto the plate (the fit had another face there), the same turn in the object's
/// frame goes on to the measured frames beside it, either way, while each follows the one before
/// it (within 0.25 s and 0.35 rad, up to the box's half turns) and is not on a plate itself.
/// Nothing for a cylinder. Exposed for tests.
PressedOnPlate PressOnPlates(const ObjectShape& shape, const std::vector<TrackEntity>& entities,
                             std::vector<TrackFrame>& frames);

/// Errors of a recovered track against a ground-truth track of the same recording, over frames
/// present in both (matched by time within 1 ms) that the recovery measured.
struct TrackErrors {
  int frames = 0;
  double position_rmse = 0;          ///< [m]
  double position_max = 0;           ///< [m]
  double axis_rmse_deg = 0;          ///< angle between axes, for frames where both have one
  double orientation_rmse_deg = 0;   ///< full rotations; `symmetric_box` compares modulo the
                                     ///< box's 180° turns
  int observability_mismatches = 0;  ///< measured frames whose rotation flag differs from the truth
};
TrackErrors CompareTracks(const ObjectTrack& recovered, const ObjectTrack& truth,
                          bool symmetric_box = false);

}  // namespace saki::perception

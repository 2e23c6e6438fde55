#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/se3.h"
#include "perception/track.h"

namespace saki::skill {

/// Thresholds that define when a smooth movement starts and ends. A minimum-jerk movement begins
/// and ends so gently (its first and last 10 % of the time cover 0.1 % of the way) that "the
/// instant it starts" is unobservable under a hand's tremor; like movement analysis generally, SAKI
/// marks a movement's start and end by how far it has gone, and uses the same definitions when it
/// generates demonstrations and when it reads them.
inline constexpr double kMovedDistance = 0.01;     ///< [m] moved from rest: attach; from hold: stop
inline constexpr double kContactDistance = 0.003;  ///< [m] felt face to board: in contact
inline constexpr double kTiltedAngle = 0.0873;     ///< [rad] (5°) off upright: tilted

/// When things happen in a scripted demonstration (the generator's ground truth, never written
/// into the track), by the definitions preparation reads them with:
struct DemoTruth {
  double attach = 0;             ///< [s] the object has moved kMovedDistance from rest
  double lift_end = 0;           ///< the object first rises `clearance` above its rest height
  double interaction_start = 0;  ///< containers: enters the opening's footprint (inscribed
                                 ///< circle); board: within kBoardApproachDistance of the board;
                                 ///< pouring: tilted more than kTiltedAngle
  std::optional<double> contact_begin, contact_end;  ///< wiping: felt face within kContactDistance
  std::optional<double> upright;  ///< pouring: back within kTiltedAngle of upright for good
  double stop = 0;                ///< within kMovedDistance of where it is released, for good
  std::optional<double> release;  ///< the hand lets go (none when the object is kept in hand)
  double clearance = 0;           ///< [m] lift clearance used for lift_end
  std::vector<std::pair<double, double>> occluded;  ///< [s] intervals without observations
};

struct Demo {
  perception::ObjectTrack track;
  DemoTruth truth;
};

/// The tasks the generator knows: can_disposal, tape_placement, wiping, pouring.
std::vector<std::string> DemoTasks();

/// A scripted human demonstration of `task`, reproducible from `seed`: the object moves the way a
/// person moves it — overlapping minimum-jerk submovements (lift, transfer with a detour, final
/// interaction), each 40 % slower or faster at random, 3 mm hand tremor (8–12 Hz) while held, 1 mm
/// measurement noise, ±1.5° orientation noise, a 0.3–0.8 s occluded stretch in transfer (bridged
/// and flagged inferred) — sampled at 30 Hz, as perception would report it, with the task's static
/// entities. Never from the robot. Throws saki::Error for an unknown task.
Demo GenerateDemo(const std::string& task, std::uint64_t seed);

/// The true motion of a scripted demonstration — the same script, hand tremor and fall as
/// GenerateDemo(task, seed), without measurement noise or scripted occlusion — for recordings
/// that render it (`saki record-demo`) and their ground truth.
struct DemoMotion {
  std::string task, object_id, object_class;
  perception::RotationObserved rotation = perception::RotationObserved::kAxis;
  std::vector<perception::TrackEntity> entities;
  DemoTruth truth;        ///< `occluded` is empty: a recording's occlusions come from rendering
  double end = 0;         ///< [s] the last sample time of GenerateDemo's track
  double held_until = 0;  ///< [s] the hand holds the object up to here
  std::function<core::SE3(double t)> pose;  ///< X_WO(t) in the world frame
};
DemoMotion GenerateDemoMotion(const std::string& task, std::uint64_t seed);

/// The lift clearance [m] preparation assumes for a task (also used by the generator's truth);
/// throws for an unknown task. TaskClearanceOr returns `fallback` instead.
double TaskClearance(const std::string& task);
double TaskClearanceOr(const std::string& task, double fallback);
/// Distance [m] from a board within which the final interaction of wiping starts.
inline constexpr double kBoardApproachDistance = 0.12;

}  // namespace saki::skill

#pragma once

#include <map>
#include <string>

#include "perception/track.h"
#include "skill/asset.h"
#include "skill/object_model.h"

namespace saki::skill {

/// Tasks the heuristic proposer knows how to read (can_disposal, tape_placement, wiping, pouring).
std::vector<std::string> HeuristicTasks();

/// The built-in proposer: derives roles, phase boundaries, contact events, requirements and
/// permitted changes from the track alone, for a known task:
///  - attach: motion onset, the start of a cubic (minimum-jerk) departure from rest, fitted;
///  - lift end: the object first rises TaskClearance(task) above its rest height;
///  - final-interaction start: entering the destination opening's footprint (bin, basket), coming
///    within kBoardApproachDistance of the board (wiping), or the tilt onset (pouring);
///  - wiping contact: the felt face arriving on and leaving the board plane;
///  - pouring: the cup upright again;
///  - end of transport: the motion stops (before release), a fitted cubic arrival at the hold.
/// Transfer is adjustable (PCHIP through the lift end, a clearance apex and the final-interaction
/// start, which removes the demonstrator's detour and tremor); the rest is protected. Throws
/// saki::Error naming the task and the step when the track does not show what the task needs.
Proposal ProposeHeuristic(const perception::ObjectTrack& track, const std::string& task,
                          const std::map<std::string, ObjectModel>& objects);

/// A box's half turns are not observable from its shape (docs/perception.md, step 10): across a
/// stretch where the object was not seen, the recovery's choice between a turn and its mirror is
/// a guess, and for a wiping eraser the guess can put the felt face on the side away from the
/// board. For the wiping task, each run of frames with an orientation (between frames without
/// one) is turned by the half turn that moves the felt to the opposite face when that brings it
/// within kBoardApproachDistance of the board and 1 cm nearer than it was (of the two such half
/// turns, the one nearer the orientation before the run). Other tasks: the track unchanged.
/// Each turned run is described in `notes` (appended). Prepare applies it before proposing.
perception::ObjectTrack TurnContactFaceToDestination(
    const perception::ObjectTrack& track, const std::string& task,
    const std::map<std::string, ObjectModel>& objects, std::string* notes = nullptr);

}  // namespace saki::skill

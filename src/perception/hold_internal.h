#pragma once

// The hand's hold on a box (docs/perception.md, step 7), shared by recover.cc and its tests.
// Include only from perception/*.cc and the module's tests.
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace saki::perception::internal {

/// [robust units] The most a candidate fit pays for disagreeing with the hold: below
/// ConsistentPath's cost of leaving a frame out, so that the hold chooses among a frame's fits
/// and never drops a frame by itself (a hand that shifts its grip would otherwise cost every
/// frame after it).
inline constexpr double kHoldCap = 15;

/// The hold's direction for a box at (R_WO, p_WO): the unit mean of the hand's world points
/// within 12 cm of its centre, in the box's frame; none with fewer than 10 such points.
std::optional<Eigen::Vector3d> HoldDirection(const Eigen::Matrix3d& R_WO,
                                             const Eigen::Vector3d& p_WO,
                                             const std::vector<Eigen::Vector3d>& hand_W);

/// [rad] The angle between two hold directions, up to the box's symmetries (a box turned half
/// about one of its axes looks the same, and its fits may be either). A hold halfway between
/// two faces that a quarter roll swaps (palm and fingers alike on the eraser's top and side)
/// reads the same either way: the hold tells the roll only where one face dominates.
double HoldTurn(const Eigen::Vector3d& direction, const Eigen::Vector3d& reference);

/// A candidate's cost for a hold `turn` [rad] off the reference: none within 0.35 rad (the
/// visible part of the hand changes with the view), then quadratic in 0.17 rad, at most kHoldCap.
double HoldCost(double turn);

}  // namespace saki::perception::internal

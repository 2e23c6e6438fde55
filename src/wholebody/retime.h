#pragma once

#include <vector>

#include <Eigen/Core>

/// Retiming: a time parameterisation of a path of waypoints under per-coordinate velocity and
/// acceleration limits, starting from a given velocity (a replacement plan starts while the robot
/// moves) and ending at rest.
///
/// The path through the waypoints is the C¹ curve q(u) with tangents from three-point differences,
/// u the time the path takes at full speed. TOPP-RA (reachability analysis: a backward pass of
/// controllable speeds, a greedy forward pass) gives the speed profile at the waypoints; the
/// output samples are the waypoints with velocities along the path and times from the profile.
/// Between samples the plan is the cubic Hermite curve through (q, q̇) — what robot::TimedPlan
/// evaluates — and every segment is then checked exactly (velocity at its ends and at its
/// extremum, acceleration at its ends, where a cubic's acceleration peaks) and slowed where it
/// exceeds a limit, until none does.
namespace saki::wholebody {

struct RetimeResult {
  std::vector<double> t;                  ///< [s] from 0, strictly increasing
  std::vector<Eigen::VectorXd> velocity;  ///< per waypoint; the first is the start velocity
  int repair_passes = 0;                  ///< segments slowed after the profile (0: none)
  /// How far the first segment carries a coordinate beyond the interval between the first two
  /// waypoints [its unit: m or rad], and which coordinate (−1: none). From rest it is 0; from a
  /// moving start that the path cannot absorb within the limits (the robot moving one way, the
  /// path turning back or stopping too soon), the first segment is stretched at the start velocity
  /// and its curve leaves the path — a caller that checked the waypoints for collisions should
  /// not send such a plan (Replan reports it as `timing_infeasible`).
  double start_excursion = 0;
  int start_excursion_coordinate = -1;
};

/// Throws saki::Error on fewer than two waypoints, mismatched sizes, non-positive limits, a start
/// velocity beyond the limits, a `start_allowance` below 1, or non-finite values. Consecutive
/// equal waypoints are kept as a pause at rest. The first segment may accelerate up to
/// `start_allowance` × max_acceleration: a caller that plans within a reserve of the robot's
/// limits lets a moving start use it (the profile is planned within max_acceleration; the cubic
/// from a given start velocity does not quite follow it).
RetimeResult Retime(const std::vector<Eigen::VectorXd>& waypoints,
                    const Eigen::VectorXd& max_velocity, const Eigen::VectorXd& max_acceleration,
                    const Eigen::VectorXd& start_velocity, double start_allowance = 1.0);

/// The time-optimal duration of the same C¹ path on a grid `subdivisions` times finer (TOPP-RA,
/// start at rest or at `start_velocity` projected on the path, end at rest): the reference retimed
/// plans are compared with.
double TimeOptimalDuration(const std::vector<Eigen::VectorXd>& waypoints,
                           const Eigen::VectorXd& max_velocity,
                           const Eigen::VectorXd& max_acceleration,
                           const Eigen::VectorXd& start_velocity, int subdivisions = 20);

/// Largest ratio of |velocity| or |acceleration| to its limit over the Hermite plan, evaluated at
/// the samples (both one-sided accelerations) and at segment midpoints; ≤ 1 when within limits.
double LimitRatio(const std::vector<Eigen::VectorXd>& waypoints, const RetimeResult& timing,
                  const Eigen::VectorXd& max_velocity, const Eigen::VectorXd& max_acceleration);

}  // namespace saki::wholebody

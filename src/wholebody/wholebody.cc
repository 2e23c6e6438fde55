#include "wholebody/wholebody.h"
#include "core/format.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "core/error.h"
#include "wholebody/retime.h"
#include "wholebody/worker.h"

namespace saki::wholebody {

using core::Format;

using Eigen::Vector3d;
using Eigen::VectorXd;

const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kUnreachable:
      return "unreachable";
    case Status::kInCollision:
      return "in_collision";
    case Status::kNotConverged:
      return "not_converged";
    case Status::kTimingInfeasible:
      return "timing_infeasible";
  }
  return "?";
}

namespace {

// Whether a build guides the free approach onto the approach line (BuildOptions::guide_weight,
// guide_samples). The unguided fallback drops those line guides only: a rim grasp's spin guides
// over the straight final approach stay, so that its fingers still arrive turned as they will
// close (without them L1's tape planned with the fingers turning 1.9 rad beside the ring).
bool Guided(const BuildOptions& build) { return build.guide_weight > 0 && build.guide_samples > 0; }
BuildOptions Unguided(BuildOptions build) {
  build.guide_samples = 0;
  return build;
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Fills status and message from the measured errors and the solver's report.
void Judge(const InvocationProblem& ip, const SolverReport& report, const SolveOptions& options,
           Summary* summary) {
  summary->converged = report.converged;
  summary->solver_reason = report.reason;
  summary->iterations = report.iterations;
  summary->cost_evaluations = report.cost_evaluations;
  summary->jacobian_evaluations = report.jacobian_evaluations;
  summary->factorizations = report.factorizations;
  summary->cost = report.cost;
  summary->total_cost = report.final_cost;
  auto where = [&](int sample) {
    const double s = ip.progress.at(sample);
    const char* part = sample < ip.first_transport  ? " (approach)"
                       : sample > ip.last_transport ? " (retreat)"
                                                    : "";
    return "sample " + std::to_string(sample) + Format(" (s = %.3f)", s) + part;
  };
  const bool far = summary->max_position_error > options.position_tolerance;
  const bool turned = summary->max_angle_error > options.angle_tolerance;
  if (far || turned) {
    summary->status = report.converged ? Status::kUnreachable : Status::kNotConverged;
    summary->message =
        far ? where(summary->max_position_sample) +
                  Format(": %.3f m short of its target", summary->max_position_error)
            : where(summary->max_angle_sample) +
                  Format(": orientation %.3f rad off its target", summary->max_angle_error);
    if (!report.converged) summary->message += " (solver: " + report.reason + ")";
    if (summary->max_penetration > options.penetration_tolerance) {
      summary->message += "; also " + where(summary->max_penetration_sample) + ": " +
                          summary->max_penetration_what +
                          Format(" by %.3f m", summary->max_penetration);
    }
  } else if (summary->max_penetration > options.penetration_tolerance) {
    summary->status = Status::kInCollision;
    summary->message = where(summary->max_penetration_sample) + ": " +
                       summary->max_penetration_what +
                       Format(" by %.3f m", summary->max_penetration);
  } else {
    summary->status = Status::kOk;
    summary->message = "ok";
  }
}

bool Better(const Summary& a, const Summary& b) {
  const bool fa = a.status == Status::kOk, fb = b.status == Status::kOk;
  if (fa != fb) return fa;
  if (!fa) {  // neither feasible: the smaller violation
    const double va = a.max_position_error + 0.1 * a.max_angle_error + a.max_penetration;
    const double vb = b.max_position_error + 0.1 * b.max_angle_error + b.max_penetration;
    return va < vb;
  }
  return a.total_cost < b.total_cost;
}

std::vector<VectorXd> SolveProblem(const InvocationProblem& ip, const SolverOptions& options,
                                   SolverReport* report) {
  BandedSolver solver(ip.problem);
  VectorXd x = solver.evaluator().Pack(ip.problem.z_init);
  *report = solver.Solve(&x, options);
  std::vector<VectorXd> z;
  solver.evaluator().Unpack(x, &z);
  return z;
}

// The penalty continuation (SolveOptions::clearance_rounds): a path `z` judged kInCollision
// (`summary`: its errors measured from `first_sample` on and judged) is solved on with the
// clearance and self-clearance weights multiplied by clearance_growth, round after round, until
// it is judged otherwise or the rounds are spent. Returns the rounds taken (0: nothing to do);
// `report` gains every round's iterations and evaluations, its costs are then at the problem's
// own weights, and `summary` is the final path's, judged on them.
int RaiseClearance(const InvocationProblem& ip, const SolverOptions& options,
                   const SolveOptions& solve, int first_sample, std::vector<VectorXd>* z,
                   SolverReport* report, Summary* summary) {
  if (solve.clearance_rounds <= 0 || summary->status != Status::kInCollision) return 0;
  // The evaluator reads the weights of the problem it was built on at every evaluation: a copy
  // whose weights grow, with its own solver.
  InvocationProblem raised = ip;
  BandedSolver solver(raised.problem);
  VectorXd x = solver.evaluator().Pack(*z);
  int rounds = 0;
  while (rounds < solve.clearance_rounds && summary->status == Status::kInCollision) {
    ++rounds;
    raised.problem.weights.clearance *= solve.clearance_growth;
    raised.problem.weights.self_clearance *= solve.clearance_growth;
    const SolverReport r = solver.Solve(&x, options);
    report->iterations += r.iterations;
    report->cost_evaluations += r.cost_evaluations;
    report->jacobian_evaluations += r.jacobian_evaluations;
    report->factorizations += r.factorizations;
    report->converged = r.converged;
    report->reason = r.reason;
    solver.evaluator().Unpack(x, z);
    MeasureErrors(ip, *z, summary, first_sample);
    Judge(ip, *report, solve, summary);  // (its costs are the raised weights' until the end)
  }
  raised.problem.weights = ip.problem.weights;
  report->final_cost = solver.evaluator().Evaluate(x, &report->cost);
  Judge(ip, *report, solve, summary);
  return rounds;
}

}  // namespace

void SeedSequentially(Problem* problem, const SolverOptions& options) {
  Problem& P = *problem;
  const int K = P.K();
  int k0 = K;
  for (const FrameGoal& g : P.goals) k0 = std::min(k0, g.sample);
  k0 = std::max(k0, P.fixed_prefix);
  if (k0 >= K || P.fixed_prefix < 1) return;
  // Before k0 the samples are fixed (then the seed continues from them) or free without goals
  // (then the seed starts at rest at the guess of k0 and the approach is blended afterwards).
  const bool from_fixed = k0 == P.fixed_prefix;
  auto time_of = [&](int k) { return k >= 0 ? P.t[k] : P.t[0] - (P.t[1] - P.t[0]) * (-k); };
  // The same robot, weights and self-collision model; goals set per sample; no view and no scene
  // obstacles. The seed reaches first: each sample meets its goals with the base wherever that
  // puts it, and the whole-path solve then moves the path clear of the scene. Seeding with the
  // obstacles (each sample kept clear of them against the two before it) stops at the first
  // obstacle the targets run into: measured 2026-12-18, the bundled local tape placement (robot
  // 0.4 m from the table) found no feasible candidate, and S5 fell from 26 to 22 of 30 closed-loop
  // trials (cup grasps missed), for one trial more in S4 and L1.
  Problem sub = P;
  sub.goals.clear();
  sub.obstacles.clear();
  sub.view.reset();
  sub.z_init = {P.z_init[k0], P.z_init[k0], P.z_init[k0]};
  sub.t = {time_of(k0 - 2), time_of(k0 - 1), time_of(k0)};
  sub.fixed_prefix = 2;
  BandedSolver solver(sub);
  const std::vector<VectorXd> guess = P.z_init;
  SolverOptions sub_options = options;
  sub_options.max_iterations = 20;
  sub_options.log = false;
  // A sample's solve is tiny (one free sample): the trials this saves cost microseconds, and
  // ending a sample a little short moves where every later one starts.
  sub_options.stop_on_fitted_decrease = false;
  VectorXd x;
  std::vector<VectorXd> z3;
  std::size_t next_goal = 0;
  for (int k = k0; k < K; ++k) {
    const bool at_rest = k == k0 && !from_fixed;
    const VectorXd& prev1 = at_rest ? guess[k0] : P.z_init[k - 1];
    const VectorXd& prev2 = at_rest ? guess[k0] : P.z_init[std::max(k - 2, 0)];
    sub.z_init[0] = prev2;
    sub.z_init[1] = prev1;
    sub.z_init[2] = at_rest ? guess[k0] : VectorXd(prev1 + (guess[k] - guess[k - 1]));
    sub.t = {time_of(k - 2), time_of(k - 1), time_of(k)};
    sub.goals.clear();
    while (next_goal < P.goals.size() && P.goals[next_goal].sample < k) ++next_goal;
    for (std::size_t i = next_goal; i < P.goals.size() && P.goals[i].sample == k; ++i) {
      sub.goals.push_back(P.goals[i]);
      sub.goals.back().sample = 2;
    }
    x = solver.evaluator().Pack(sub.z_init);
    solver.Solve(&x, sub_options);
    solver.evaluator().Unpack(x, &z3);
    P.z_init[k] = z3[2];
  }
  if (from_fixed) return;
  const int f = P.fixed_prefix - 1;  // the last fixed sample
  const VectorXd z_f = P.z_init[f];
  for (int k = f + 1; k < k0; ++k) {
    double u = static_cast<double>(k - f) / (k0 - f);
    u = u * u * (3 - 2 * u);
    P.z_init[k] = z_f + u * (P.z_init[k0] - z_f);
  }
}

void MeasureErrors(const InvocationProblem& ip, const std::vector<VectorXd>& z, Summary* summary,
                   int first_sample) {
  const Problem& P = ip.problem;
  const robot::Model& model = *P.model;
  SAKI_THROW_UNLESS(static_cast<int>(z.size()) == P.K(),
                    "MeasureErrors: " + std::to_string(z.size()) + " configurations for " +
                        std::to_string(P.K()) + " samples");
  summary->max_position_error = 0;
  summary->max_position_sample = -1;
  summary->max_angle_error = 0;
  summary->max_angle_sample = -1;
  for (const FrameGoal& g : P.goals) {
    if (g.sample < first_sample || (g.term != Term::kObject && g.term != Term::kTcp)) continue;
    const core::SE3 X = model.Pose(g.frame, z[g.sample]);
    const Vector3d origin = X * g.in_frame[0];
    const double e = std::max(0.0, (origin - g.target[0]).norm() - g.allowance);
    if (e > summary->max_position_error) {
      summary->max_position_error = e;
      summary->max_position_sample = g.sample;
    }
    for (int p = 1; p < g.count; ++p) {
      const Vector3d a = X * g.in_frame[p] - origin, b = g.target[p] - g.target[0];
      if (a.norm() < 1e-12 || b.norm() < 1e-12) continue;
      const double c = std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0);
      const double angle = std::max(0.0, std::acos(c) - g.angle_allowance);
      if (angle > summary->max_angle_error) {
        summary->max_angle_error = angle;
        summary->max_angle_sample = g.sample;
      }
    }
  }
  summary->max_penetration = 0;
  summary->max_penetration_sample = -1;
  summary->max_penetration_what.clear();
  if (P.obstacles.empty() && P.body_boxes.empty() && P.self_pairs.empty()) return;
  // The sphere bodies, posed together per sample (chains shared), and the boxes' rotations and
  // bounding radii (a sphere farther than that from a box's centre cannot touch it).
  std::vector<robot::FrameIndex> bodies;
  std::vector<int> body_of(P.spheres.size());
  for (std::size_t s = 0; s < P.spheres.size(); ++s) {
    if (bodies.empty() || bodies.back() != P.spheres[s].body) bodies.push_back(P.spheres[s].body);
    body_of[s] = static_cast<int>(bodies.size()) - 1;
  }
  std::vector<core::SE3> X_bodies(bodies.size());
  std::vector<Eigen::Matrix3d> R_box;
  std::vector<double> bound;
  for (const Box& box : P.obstacles) {
    R_box.push_back(box.pose.rotation().matrix());
    bound.push_back(box.half_size.norm());
  }
  std::vector<Eigen::Matrix3d> R_body;
  std::vector<double> body_bound;
  for (const Box& box : P.body_boxes) {
    R_body.push_back(box.pose.rotation().matrix());
    body_bound.push_back(box.half_size.norm());
  }
  std::vector<Vector3d> centres(P.spheres.size());
  // Broad phases by body (the clusters are the runs of `bodies`): a body pair farther apart
  // than both bounds holds no touching pair of spheres, a body clear of a box no sphere in it.
  const std::vector<SphereCluster> clusters = SphereClusters(P.spheres);
  std::vector<Vector3d> body_mean(bodies.size());
  std::vector<std::array<int, 2>> body_pairs;  // distinct, in pair order
  std::vector<int> pair_body_pair;
  for (const auto& pair : P.self_pairs) {
    const std::array<int, 2> key{body_of[pair[0]], body_of[pair[1]]};
    auto it = std::find(body_pairs.begin(), body_pairs.end(), key);
    if (it == body_pairs.end()) it = body_pairs.insert(body_pairs.end(), key);
    pair_body_pair.push_back(static_cast<int>(it - body_pairs.begin()));
  }
  std::vector<char> body_pair_near(body_pairs.size());
  std::vector<std::size_t> active;  // per sample: the obstacles in force
  std::vector<char> body_box_near(bodies.size() * P.obstacles.size());
  auto deeper = [&](double depth, int k, const std::string& what) {
    if (depth > summary->max_penetration) {
      summary->max_penetration = depth;
      summary->max_penetration_sample = k;
      summary->max_penetration_what = what;
    }
  };
  const std::size_t B = bodies.size(), NB = P.body_boxes.size();
  std::vector<char> needed(B), body_near_body(B * NB);
  std::vector<char> against_body(B, 0);  // a body with spheres checked against the body boxes
  for (std::size_t s = 0; s < P.spheres.size(); ++s) {
    if (P.spheres[s].group != Problem::kGroupBody) against_body[body_of[s]] = 1;
  }
  // Fixed samples (the measured start) are what they are: only the planned ones count.
  for (int k = std::max(first_sample, P.fixed_prefix); k < P.K(); ++k) {
    model.Poses(bodies, z[k], X_bodies.data());
    const core::SE3 X_WB(core::SO3::RotZ(z[k][2]), Vector3d(z[k][0], z[k][1], 0.0));
    const core::SE3 X_BW = X_WB.Inverse();
    // Per body first (its spheres' bound, the cluster): which of the robot's boxes, the other
    // arm's bodies and the obstacles in force it may touch; only the spheres of bodies that may
    // touch something are placed and checked (a sphere outside its body's bound touches nothing
    // the bound does not).
    active.clear();
    for (std::size_t b = 0; b < P.obstacles.size(); ++b) {
      if (k >= P.obstacles[b].first_sample && k <= P.obstacles[b].last_sample) active.push_back(b);
    }
    for (std::size_t b = 0; b < B; ++b) {
      body_mean[b] = X_bodies[b] * clusters[b].mean;
      bool near_any = false;
      const Vector3d mean_B = X_BW * body_mean[b];
      for (std::size_t i = 0; i < NB && against_body[b]; ++i) {
        const bool near = (mean_B - P.body_boxes[i].pose.translation()).norm() <=
                          body_bound[i] + clusters[b].radius + 1e-9;
        body_near_body[b * NB + i] = near;
        near_any = near_any || near;
      }
      for (std::size_t a = 0; a < active.size(); ++a) {
        const bool near = (body_mean[b] - P.obstacles[active[a]].pose.translation()).norm() <=
                          bound[active[a]] + clusters[b].radius + 1e-9;
        body_box_near[b * P.obstacles.size() + a] = near;
        near_any = near_any || near;
      }
      needed[b] = near_any;
    }
    for (std::size_t q = 0; q < body_pairs.size(); ++q) {
      const int a = body_pairs[q][0], b = body_pairs[q][1];
      body_pair_near[q] =
          (body_mean[a] - body_mean[b]).norm() < clusters[a].radius + clusters[b].radius + 1e-9;
      if (body_pair_near[q]) needed[a] = needed[b] = 1;
    }
    for (std::size_t s = 0; s < P.spheres.size(); ++s) {
      if (needed[body_of[s]]) centres[s] = X_bodies[body_of[s]] * P.spheres[s].center;
    }
    // The arms against the robot's own body (boxes fixed in the base frame) and each other.
    for (std::size_t s = 0; s < P.spheres.size(); ++s) {
      const Sphere& sphere = P.spheres[s];
      if (sphere.group == Problem::kGroupBody || !needed[body_of[s]]) continue;
      const Vector3d c_B = X_BW * centres[s];
      for (std::size_t b = 0; b < NB; ++b) {
        if (!body_near_body[body_of[s] * NB + b]) continue;
        const Box& box = P.body_boxes[b];
        if ((box.ignore_groups >> sphere.group) & 1u) continue;
        if ((c_B - box.pose.translation()).norm() > body_bound[b] + sphere.radius) continue;
        Vector3d gradient;
        const double depth = sphere.radius - BoxSignedDistance(R_body[b], box.pose.translation(),
                                                               box.half_size, c_B, &gradient);
        if (depth > summary->max_penetration) {
          deeper(depth, k, sphere.name + " inside the robot's " + box.name);
        }
      }
    }
    for (std::size_t p = 0; p < P.self_pairs.size(); ++p) {
      if (!body_pair_near[pair_body_pair[p]]) continue;
      const auto& pair = P.self_pairs[p];
      const Sphere &a = P.spheres[pair[0]], &b = P.spheres[pair[1]];
      const double depth = a.radius + b.radius - (centres[pair[0]] - centres[pair[1]]).norm();
      if (depth > summary->max_penetration) deeper(depth, k, a.name + " inside " + b.name);
    }
    // Against the obstacles whose samples include this one (a body whose spheres' bound is
    // clear of a box has no sphere in it).
    for (std::size_t s = 0; s < P.spheres.size(); ++s) {
      if (!needed[body_of[s]]) continue;
      const Sphere& sphere = P.spheres[s];
      const Vector3d& c = centres[s];
      for (std::size_t a = 0; a < active.size(); ++a) {
        if (!body_box_near[body_of[s] * P.obstacles.size() + a]) continue;
        const std::size_t b = active[a];
        const Box& box = P.obstacles[b];
        if ((box.ignore_groups >> sphere.group) & 1u) continue;
        if ((c - box.pose.translation()).norm() > bound[b] + sphere.radius) continue;
        Vector3d gradient;
        const double depth = sphere.radius - BoxSignedDistance(R_box[b], box.pose.translation(),
                                                               box.half_size, c, &gradient);
        if (depth > summary->max_penetration) {
          summary->max_penetration = depth;
          summary->max_penetration_sample = k;
          summary->max_penetration_what = sphere.name + " inside " + box.name;
        }
      }
    }
  }
}

robot::TimedPlan TimePath(const robot::Model& model, const std::vector<VectorXd>& z,
                          const std::vector<GripperEvent>& gripper, const VectorXd& start_velocity,
                          double gripper_dwell, std::vector<int>* plan_index,
                          RetimeResult* first_piece, double acceleration_reserve) {
  const int K = static_cast<int>(z.size());
  SAKI_THROW_UNLESS(K >= 2, "TimePath: needs at least two samples");
  SAKI_THROW_UNLESS(std::isfinite(gripper_dwell) && gripper_dwell >= 0,
                    "TimePath: gripper_dwell must be finite and ≥ 0");
  SAKI_THROW_UNLESS(acceleration_reserve >= 0 && acceleration_reserve < 1,
                    "TimePath: acceleration_reserve " + std::to_string(acceleration_reserve) +
                        " must be in [0, 1)");
  VectorXd vmax = model.max_velocity(), amax = model.max_acceleration();
  // World-frame base rates: each within min(vx, vy)/√2 keeps the speed within both base-frame
  // limits whatever the heading.
  const double v_planar = std::min(vmax[0], vmax[1]) / std::numbers::sqrt2;
  const double a_planar = std::min(amax[0], amax[1]) / std::numbers::sqrt2;
  vmax[0] = vmax[1] = v_planar;
  amax[0] = amax[1] = a_planar;
  amax *= 1 - acceleration_reserve;
  const double start_allowance = 1 / (1 - acceleration_reserve);
  // Pieces between the gripper commands after the first sample: each ends at rest.
  std::vector<int> stops;
  for (const GripperEvent& e : gripper) {
    SAKI_THROW_UNLESS(e.sample >= 0 && e.sample < K,
                      "TimePath: gripper command at sample " + std::to_string(e.sample) +
                          " outside the path's " + std::to_string(K) + " samples");
    if (e.sample > 0 && e.sample < K - 1 && (stops.empty() || stops.back() != e.sample)) {
      stops.push_back(e.sample);
    }
  }
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  stops.push_back(K - 1);

  robot::TimedPlan plan;
  plan_index->assign(K, 0);
  std::vector<double> sample_time(K, 0.0);
  plan.t.push_back(0.0);
  plan.z.push_back(z[0]);
  plan.zdot.push_back(start_velocity);
  VectorXd v0 = start_velocity;
  int begin = 0;
  std::vector<VectorXd> piece;
  for (const int end : stops) {
    piece.assign(z.begin() + begin, z.begin() + end + 1);
    const RetimeResult r = Retime(piece, vmax, amax, v0, begin == 0 ? start_allowance : 1.0);
    if (first_piece != nullptr && begin == 0) *first_piece = r;
    const double t0 = plan.t.back();
    for (int i = 1; i <= end - begin; ++i) {
      plan.t.push_back(t0 + r.t[i]);
      plan.z.push_back(piece[i]);
      plan.zdot.push_back(r.velocity[i]);
      (*plan_index)[begin + i] = static_cast<int>(plan.t.size()) - 1;
      sample_time[begin + i] = plan.t.back();
    }
    if (end < K - 1 && gripper_dwell > 0) {  // wait at rest for the fingers
      plan.t.push_back(plan.t.back() + gripper_dwell);
      plan.z.push_back(z[end]);
      plan.zdot.push_back(VectorXd::Zero(z[end].size()));
      (*plan_index)[end] = static_cast<int>(plan.t.size()) - 1;
    }
    v0 = VectorXd::Zero(z[0].size());
    begin = end;
  }
  for (const GripperEvent& e : gripper) {
    plan.gripper.push_back({sample_time[e.sample], e.arm, e.opening});
  }
  std::stable_sort(
      plan.gripper.begin(), plan.gripper.end(),
      [](const robot::GripperCommand& a, const robot::GripperCommand& b) { return a.t < b.t; });
  plan.Validate(model.nz(), static_cast<int>(model.arms().size()));
  return plan;
}

InvocationPlan Solve(const robot::Model& model, const grounding::InvocationTargets& targets,
                     const scene::Scene& scene, const VectorXd& z_start,
                     const SolveOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  SAKI_THROW_UNLESS(z_start.size() == model.nz() && z_start.allFinite(),
                    "whole-body solve for " + targets.invocation +
                        ": the start configuration must have " + std::to_string(model.nz()) +
                        " finite entries");
  SAKI_THROW_UNLESS(!options.yaw_offsets.empty(),
                    "whole-body solve: SolveOptions::yaw_offsets is empty");
  SAKI_THROW_UNLESS(options.clearance_rounds >= 0 && std::isfinite(options.clearance_growth) &&
                        options.clearance_growth > 1,
                    "whole-body solve: SolveOptions::clearance_rounds " +
                        std::to_string(options.clearance_rounds) + " must be at least 0 and " +
                        "clearance_growth " + std::to_string(options.clearance_growth) +
                        " above 1");
  for (const double slower : options.slower_time_scales) {
    SAKI_THROW_UNLESS(std::isfinite(slower) && slower > 0,
                      "whole-body solve: SolveOptions::slower_time_scales holds " +
                          std::to_string(slower) + " (must be positive)");
  }
  // Heading toward the object, unless the robot is already next to it.
  const Eigen::Vector2d to_object = targets.anchors.a.head<2>() - z_start.head<2>();
  const double toward =
      to_object.norm() > 0.3 ? std::atan2(to_object.y(), to_object.x()) : z_start[2];
  InvocationPlan best;
  bool have = false;
  bool best_timed = false;  // best.plan already holds its timed plan (retimed while measured)
  int tried = 0;
  double t_build = 0, t_seed = 0, t_solve = 0, t_measure = 0;
  SolverOptions path_solver = options.solver;
  path_solver.presumed_rejections = options.path_presumed_rejections;
  // The candidates that met their targets with a robot part in the scene, by the stage (one
  // call of try_offsets) that tried them: the rescue's, when no candidate is feasible.
  std::vector<std::pair<int, InvocationPlan>> colliding;
  int stage = 0;
  auto try_offsets = [&](const std::vector<double>& offsets, const BuildOptions& build) {
    for (const double offset : offsets) {
      InvocationPlan candidate;
      auto t0 = std::chrono::steady_clock::now();
      candidate.problem =
          BuildInvocationProblem(model, targets, scene, z_start, toward + offset, build);
      candidate.summary.guided = Guided(build);
      t_build += Seconds(t0);
      t0 = std::chrono::steady_clock::now();
      if (options.sequential_seed) SeedSequentially(&candidate.problem.problem, options.solver);
      t_seed += Seconds(t0);
      t0 = std::chrono::steady_clock::now();
      SolverReport report;
      candidate.z = SolveProblem(candidate.problem, path_solver, &report);
      t_solve += Seconds(t0);
      // While the errors are measured, an idle worker thread times the candidate's path in case
      // it is the one kept (the same plan as timing it afterwards; nothing is done on a busy or
      // absent worker, nor kept when the timing fails — the kept candidate is then timed below).
      bool timed = false;
      auto retime = [&] {
        try {
          candidate.plan = TimePath(model, candidate.z, candidate.problem.gripper,
                                    VectorXd::Zero(model.nz()), options.gripper_dwell,
                                    &candidate.plan_index, nullptr, options.acceleration_reserve);
          timed = true;
        } catch (const std::exception&) {
          timed = false;
        }
      };
      auto measure = [&] {
        const auto t_measure_start = std::chrono::steady_clock::now();
        MeasureErrors(candidate.problem, candidate.z, &candidate.summary);
        Judge(candidate.problem, report, options, &candidate.summary);
        t_measure += Seconds(t_measure_start);
      };
      if (!internal::RunHereMaybeThere(measure, retime)) timed = false;  // not taken: not timed
      candidate.summary.base_yaw = toward + offset;
      candidate.summary.time_scale = build.time_scale;
      ++tried;
      if (candidate.summary.status == Status::kInCollision && options.clearance_rounds > 0) {
        colliding.push_back({stage, candidate});
      }
      if (!have || Better(candidate.summary, best.summary)) {
        best = std::move(candidate);
        best_timed = timed;
        have = true;
      }
    }
    ++stage;
  };
  // Every heading, guided then unguided, at one pace (BuildOptions::time_scale).
  auto try_pace = [&](const BuildOptions& build) {
    try_offsets(options.yaw_offsets, build);
    if (best.summary.status != Status::kOk) try_offsets(options.fallback_yaw_offsets, build);
    // The guides pull the free approach onto the approach line; at the edge of reach that can
    // leave the solve in a worse local minimum than without them.
    if (best.summary.status != Status::kOk && Guided(build)) {
      const BuildOptions unguided = Unguided(build);
      try_offsets(options.yaw_offsets, unguided);
      if (best.summary.status != Status::kOk) try_offsets(options.fallback_yaw_offsets, unguided);
    }
  };
  try_pace(options.build);
  for (const double slower : options.slower_time_scales) {
    if (best.summary.status == Status::kOk) break;
    BuildOptions build = options.build;
    build.time_scale *= slower;
    try_pace(build);
  }
  // The rescue: no candidate is feasible, and some met their targets in collision (the penalty
  // traded a few centimetres of the chassis in a table for a few millimetres of reach). They are
  // solved on with the clearance raised (RaiseClearance), stage by stage in the order tried,
  // until a stage gives a feasible one; the best is kept.
  for (std::size_t i = 0; i < colliding.size() && best.summary.status != Status::kOk;) {
    const int this_stage = colliding[i].first;
    for (; i < colliding.size() && colliding[i].first == this_stage; ++i) {
      InvocationPlan& candidate = colliding[i].second;
      const auto t0 = std::chrono::steady_clock::now();
      SolverReport report;
      report.iterations = candidate.summary.iterations;
      report.cost_evaluations = candidate.summary.cost_evaluations;
      report.jacobian_evaluations = candidate.summary.jacobian_evaluations;
      report.factorizations = candidate.summary.factorizations;
      candidate.summary.clearance_rounds = RaiseClearance(
          candidate.problem, options.solver, options, 0, &candidate.z, &report, &candidate.summary);
      t_solve += Seconds(t0);
      ++tried;
      if (Better(candidate.summary, best.summary)) {
        best = std::move(candidate);
        best_timed = false;
      }
    }
  }
  best.summary.candidates_tried = tried;
  const auto t_retime = std::chrono::steady_clock::now();
  if (!best_timed) {
    best.plan =
        TimePath(model, best.z, best.problem.gripper, VectorXd::Zero(model.nz()),
                 options.gripper_dwell, &best.plan_index, nullptr, options.acceleration_reserve);
  }
  best.summary.retime_seconds = Seconds(t_retime);
  best.summary.build_seconds = t_build;
  best.summary.seed_seconds = t_seed;
  best.summary.solve_seconds = t_solve;
  best.summary.measure_seconds = t_measure;
  best.summary.seconds = Seconds(started);
  return best;
}

InvocationPlan Replan(const robot::Model& model, const InvocationPlan& source,
                      const grounding::InvocationTargets& targets, const scene::Scene& scene,
                      int boundary, const SolveOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  const int K = source.problem.problem.K();
  const std::string what = "replan of " + targets.invocation;
  SAKI_THROW_UNLESS(
      static_cast<int>(source.z.size()) == K && static_cast<int>(source.plan_index.size()) == K,
      what + ": the source plan is incomplete (no solved path)");
  SAKI_THROW_UNLESS(boundary >= 0 && boundary < K - 1,
                    what + ": boundary sample " + std::to_string(boundary) + " outside [0, " +
                        std::to_string(K - 2) + "]");
  InvocationPlan out;
  auto t0 = std::chrono::steady_clock::now();
  // The same formulation as the source (guided or not), so that its path is the warm start of
  // the same problem. (Without the guides a replan during the approach lets the fingers' spin
  // drift over the final approach again: local tape 13 instead of 15 of 15.)
  out.problem =
      BuildInvocationProblem(model, targets, scene, source.z[0], source.summary.base_yaw,
                             source.summary.guided ? options.build : Unguided(options.build));
  out.summary.guided = source.summary.guided && Guided(options.build);
  Problem& P = out.problem.problem;
  if (P.K() != K) {
    throw Error(what + ": the revised targets make " + std::to_string(P.K()) +
                " samples, the source plan has " + std::to_string(K) +
                " (the same invocation must keep its target samples)");
  }
  P.z_init = source.z;  // warm start; samples up to the boundary stay exactly as they were
  P.t = source.problem.problem.t;
  P.fixed_prefix = boundary + 1;
  if (options.replan_continuity_weight > 0) {
    Continuity c;
    c.reference = source.z;
    c.first = std::max(1, boundary);
    c.last = K - 2;
    c.weight = options.replan_continuity_weight;
    P.continuity = std::move(c);
  }
  P.Validate();
  out.summary.build_seconds = Seconds(t0);
  t0 = std::chrono::steady_clock::now();
  SolverReport report;
  SolverOptions solver = options.solver;
  if (options.replan_iterations > 0) {
    solver.max_iterations = std::min(solver.max_iterations, options.replan_iterations);
  }
  out.z = SolveProblem(out.problem, solver, &report);
  out.summary.solve_seconds = Seconds(t0);
  out.summary.base_yaw = source.summary.base_yaw;
  out.summary.time_scale = source.summary.time_scale;
  out.summary.candidates_tried = 1;

  // Timing: the source plan up to the boundary's plan sample, then the rest retimed from its state
  // — here, while the errors are measured on the solver's worker thread (the two read the solved
  // path only; the replan's two most expensive parts after the solve, about equal).
  const int pb = source.plan_index[boundary];
  std::vector<GripperEvent> rest_gripper;
  for (const GripperEvent& e : out.problem.gripper) {
    if (e.sample > boundary) rest_gripper.push_back({e.sample - boundary, e.arm, e.opening});
  }
  std::vector<int> rest_index;
  RetimeResult first_piece;
  robot::TimedPlan tail;
  auto measure = [&] {
    const auto t_measure = std::chrono::steady_clock::now();
    MeasureErrors(out.problem, out.z, &out.summary, boundary + 1);
    Judge(out.problem, report, options, &out.summary);
    out.summary.measure_seconds = Seconds(t_measure);
  };
  t0 = std::chrono::steady_clock::now();
  auto retime = [&] {
    const std::vector<VectorXd> rest(out.z.begin() + boundary, out.z.end());
    tail = TimePath(model, rest, rest_gripper, source.plan.zdot[pb], options.gripper_dwell,
                    &rest_index, &first_piece, options.acceleration_reserve);
  };
  internal::RunBoth(retime, measure);
  // The continuation only where the replan runs to convergence (a capped one, the executive's
  // real-time tick, is judged as it is and run uncapped when it falls short), and only for a
  // path in collision: then solved on, judged and retimed again.
  if (options.replan_iterations == 0 && out.summary.status == Status::kInCollision) {
    const auto t_raise = std::chrono::steady_clock::now();
    out.summary.clearance_rounds =
        RaiseClearance(out.problem, solver, options, boundary + 1, &out.z, &report, &out.summary);
    out.summary.solve_seconds += Seconds(t_raise);
    retime();
  }
  out.summary.start_excursion = first_piece.start_excursion;
  if (out.summary.status == Status::kOk &&
      first_piece.start_excursion > options.max_start_excursion) {
    out.summary.status = Status::kTimingInfeasible;
    out.summary.message =
        "sample " + std::to_string(boundary) +
        " (the boundary): the robot's motion there cannot be absorbed by the revised path — its "
        "first segment carries " +
        model.config_names()[first_piece.start_excursion_coordinate] + " " +
        core::Format("%.3f", first_piece.start_excursion) + " past the next sample (limit " +
        core::Format("%.3f", options.max_start_excursion) + ")";
  }
  robot::TimedPlan& plan = out.plan;
  plan.id = source.plan.id;
  plan.start_time = source.plan.start_time;
  plan.t.assign(source.plan.t.begin(), source.plan.t.begin() + pb + 1);
  plan.z.assign(source.plan.z.begin(), source.plan.z.begin() + pb + 1);
  plan.zdot.assign(source.plan.zdot.begin(), source.plan.zdot.begin() + pb + 1);
  const double t_boundary = plan.t.back();
  for (const robot::GripperCommand& c : source.plan.gripper) {
    if (c.t <= t_boundary) plan.gripper.push_back(c);
  }
  for (std::size_t i = 1; i < tail.t.size(); ++i) {
    plan.t.push_back(t_boundary + tail.t[i]);
    plan.z.push_back(tail.z[i]);
    plan.zdot.push_back(tail.zdot[i]);
  }
  for (const robot::GripperCommand& c : tail.gripper) {
    if (c.t > 0) plan.gripper.push_back({t_boundary + c.t, c.arm, c.opening});
  }
  out.plan_index.assign(source.plan_index.begin(), source.plan_index.begin() + boundary + 1);
  for (int i = 1; i < static_cast<int>(rest_index.size()); ++i) {
    out.plan_index.push_back(pb + rest_index[i]);
  }
  plan.Validate(model.nz(), static_cast<int>(model.arms().size()));
  out.summary.retime_seconds = Seconds(t0);
  out.summary.seconds = Seconds(started);
  return out;
}

}  // namespace saki::wholebody

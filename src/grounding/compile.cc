#include "grounding/compile.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "grounding/set_down.h"

namespace saki::grounding {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;
using skill::ContactEventKind;
using skill::RoleKind;

[[noreturn]] void Fail(const assembly::Invocation& inv, const std::string& what) {
  throw Error("grounding invocation " + inv.id + " (" + inv.asset + "): " + what);
}

Matrix3d RotZ(double yaw) { return Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix(); }

// The frame the demonstrated release is expressed in: a container's opening, a board's surface, or
// the entity's own frame; for the source entity (pose and size only), the top of its box where the
// scene entity has an opening or a surface.
struct ReferenceFrames {
  core::SE3 source, now;
};
ReferenceFrames Frames(const perception::TrackEntity& source, const scene::Entity& now) {
  const core::SE3 top = source.pose * core::SE3::Translation({0, 0, 0.5 * source.size.z()});
  if (now.geometry.opening) return {top, now.OpeningPose()};
  if (now.geometry.surface) return {top, now.SurfacePose()};
  return {source.pose, now.estimate.pose};
}

const skill::Role& RoleOfKind(const skill::SkillAsset& a, RoleKind kind) {
  for (const skill::Role& r : a.roles) {
    if (r.kind == kind) return r;
  }
  throw Error("skill \"" + a.id + "\" has no role of that kind");
}

// The rotation taking unit vector a onto unit vector b by the shortest arc.
Matrix3d Align(const Vector3d& a, const Vector3d& b) {
  return Quaterniond::FromTwoVectors(a, b).toRotationMatrix();
}

Quaterniond Canonical(Quaterniond q) {
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  return q;
}

// TCP targets of the manipulating arm from the object's orientation: full, or the object axis with
// a chosen spin (R_WO is then a representative: the TCP may turn about the object axis).
ArmTarget TcpFrom(const TargetSample& s, const Matrix3d& R_WO, const core::SE3& X_OE,
                  const Vector3d& object_axis, skill::ArmChoice arm, bool closed) {
  ArmTarget t;
  t.arm = arm;
  t.position = s.position + R_WO * X_OE.translation();
  t.gripper_closed = closed;
  const Matrix3d R_OE = X_OE.rotation().matrix();
  if (s.constrained == Constrained::kFull) {
    t.constrained = Constrained::kFull;
    t.orientation = Canonical(Quaterniond(R_WO * R_OE));
  } else if (s.constrained == Constrained::kAxis) {
    t.constrained = Constrained::kAxis;
    t.axis_in_tcp = (R_OE.transpose() * object_axis).normalized();
    t.axis_world = *s.axis;
  }
  return t;
}

// Plane-and-circle fit of 3D points (an arc): centre, unit normal and radius.
struct Arc {
  Vector3d centre, normal;
  double radius;
};
Arc FitArc(const std::vector<Vector3d>& points) {
  Vector3d mean = Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Matrix3d C = Matrix3d::Zero();
  for (const auto& p : points) C += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(C);
  const Vector3d n = eig.eigenvectors().col(0), e1 = eig.eigenvectors().col(2), e2 = n.cross(e1);
  // Kåsa fit in the plane: x² + y² + D x + E y + F = 0.
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double x = (points[i] - mean).dot(e1), y = (points[i] - mean).dot(e2);
    A.row(i) << x, y, 1.0;
    b[i] = -(x * x + y * y);
  }
  const Eigen::Vector3d d = A.colPivHouseholderQr().solve(b);
  const double cx = -0.5 * d[0], cy = -0.5 * d[1];
  return {mean + cx * e1 + cy * e2, n, std::sqrt(std::max(0.0, cx * cx + cy * cy - d[2]))};
}

double SignedAngle(const Vector3d& from, const Vector3d& to, const Vector3d& axis) {
  return std::atan2(axis.dot(from.cross(to)), from.dot(to));
}

struct Context {
  const assembly::Invocation& inv;
  const skill::SkillAsset& asset;
  const scene::Scene& scene;
  const skill::ObjectModel& object;
  const GroundingOptions& options;
  std::string manipulated_role, reference_role;
  const scene::Entity* object_entity = nullptr;
  const scene::Entity* reference_entity = nullptr;
  const perception::TrackEntity* reference_source = nullptr;
};

double ProgressOf(const skill::SkillAsset& a, int sample) {
  return std::clamp(a.ProgressOf(sample), 0.0, 1.0);
}

// The object's footprint radius seen from above when upright.
double FootprintRadius(const skill::ObjectModel& m) {
  switch (m.shape) {
    case skill::ShapeKind::kCylinder:
    case skill::ShapeKind::kSphere:
      return m.size[0];
    case skill::ShapeKind::kBox:
      return 0.5 * m.size.head<2>().norm();
  }
  return 0;
}

// Whether footprint `f` is what an object at `a` with its bottom at height `bottom` stands on:
// its top within 3 cm of that bottom, `a` inside it.
bool Supports(const Footprint& f, const Vector3d& a, double bottom) {
  return std::abs(f.top - bottom) <= 0.03 && f.Depth(a.head<2>()) > 0;
}

// How close [m] the hand's way in passes to entities that stand as high as the grasp: the
// horizontal line from the object's wall back kApproachReach along the approach (the straight
// final approach and the wrist behind it), against every entity but the object and its support.
constexpr double kApproachReach = 0.25;
double ApproachClearance(const Context& c, const Vector3d& a, const Vector3d& approach_h,
                         double object_radius) {
  const double bottom = a.z() - c.object.half_height();
  double clearance = INFINITY;
  for (const scene::Entity& e : c.scene.entities()) {
    if (&e == c.object_entity || e.geometry.size.size() == 0) continue;
    const Footprint f = Footprint::Of(e);
    if (f.top < a.z() - 0.05) continue;  // below the hand
    if (Supports(f, a, bottom)) continue;
    for (int i = 0; i <= 10; ++i) {
      const double back = object_radius + kApproachReach * i / 10.0;
      clearance = std::min(clearance, f.Gap((a - back * approach_h).head<2>()));
    }
  }
  return clearance;
}

// The object's start orientation: full estimates as they are; a symmetric object's spin chosen so
// the grasp approaches from the robot's side — turned by up to 90° when another entity (the
// tray beside a cup) stands in the hand's way in, to the smallest turn that clears it by 8 cm.
Matrix3d StartRotation(const Context& c, const Vector3d& axis0) {
  if (c.object.symmetry_axis) {
    const Vector3d axis_O = *c.object.symmetry_axis;
    const Matrix3d R_align = Align(axis_O, axis0);
    const Vector3d approach_O = c.asset.grasp_approach;
    const Vector3d a = c.object_entity->estimate.pose.translation();
    const Vector3d to_object(a.x() - c.options.robot_position.x(),
                             a.y() - c.options.robot_position.y(), 0);
    // Spin about axis0 so the approach's horizontal part points from the robot to the object.
    const Vector3d approach = R_align * approach_O;
    const Vector3d h = approach - approach.dot(axis0) * axis0;
    const Vector3d want = to_object - to_object.dot(axis0) * axis0;
    if (h.norm() < 1e-9 || want.norm() < 1e-9) return R_align;
    double spin = SignedAngle(h.normalized(), want.normalized(), axis0);
    // Only a side approach (mostly horizontal) passes beside other entities.
    if (h.norm() > 0.7 * approach.norm() && std::abs(axis0.z()) > 0.9) {
      constexpr double kClear = 0.08;
      const double r = FootprintRadius(c.object);
      double best_turn = 0, best_clearance = -INFINITY;
      for (const double turn : {0.0, 0.35, -0.35, 0.7, -0.7, 1.05, -1.05, 1.4, -1.4, 1.57, -1.57}) {
        const Vector3d d = Eigen::AngleAxisd(turn, axis0) * want.normalized();
        const double clearance = ApproachClearance(c, a, Vector3d(d.x(), d.y(), 0), r);
        if (clearance >= kClear) {
          best_turn = turn;
          break;
        }
        if (clearance > best_clearance + 1e-9) best_turn = turn, best_clearance = clearance;
      }
      spin += best_turn;
    }
    return Eigen::AngleAxisd(spin, axis0).toRotationMatrix() * R_align;
  }
  return c.object_entity->estimate.pose.rotation().matrix();
}

// The entity the object stands on at `a` (a table; Supports).
std::optional<Footprint> SupportUnder(const Context& c, const scene::Scene& scene,
                                      const Vector3d& a) {
  const double bottom = a.z() - c.object.half_height();
  for (const scene::Entity& e : scene.entities()) {
    if (&e == c.object_entity || &e == c.reference_entity || e.geometry.size.size() == 0) continue;
    const Footprint f = Footprint::Of(e);
    if (Supports(f, a, bottom)) return f;
  }
  return std::nullopt;
}

// A set-down beside the reference (the demonstration released the object clear of the
// reference's footprint, as a cup beside the tray it poured into) keeps the demonstrated gap, up
// to 0.1 m, on the new layout: the samples after the final interaction (from the last phase's
// start) shift smoothly by the smallest move away from the reference that restores it while the
// object stays on its support. Throws when no such set-down exists.
void KeepSetDownClear(const Context& c, const scene::Scene& scene, const Vector3d& a,
                      const Vector3d& source_release, double s_interaction_start,
                      InvocationTargets* out) {
  const double r = FootprintRadius(c.object);
  const double source_gap = Footprint::Of(*c.reference_source).Gap(source_release.head<2>()) - r;
  if (source_gap <= 0.01) return;  // released into or onto the reference: nothing to keep clear
  out->set_down = true;
  SetDownRequest q;
  q.release = out->samples.back().position.head<2>();
  q.object_radius = r;
  q.reference = Footprint::Of(*c.reference_entity);
  q.required_gap = std::min(source_gap, 0.1);
  q.support = SupportUnder(c, scene, a);
  const SetDownShift shift = FindSetDownShift(q);
  if (!shift.found)
    Fail(c.inv, "set-down beside \"" + c.reference_entity->id + "\": " + shift.reason);
  if (shift.shift.norm() < 1e-9) return;
  const double s_from = std::max(out->phases.back().s_begin, s_interaction_start);
  for (TargetSample& t : out->samples) {
    if (t.s <= s_from) continue;
    const double w = Smoothstep((t.s - s_from) / std::max(1.0 - s_from, 1e-9));
    t.position.head<2>() += w * shift.shift;
  }
}

InvocationTargets Compile(const assembly::Invocation& inv, const skill::SkillAsset& asset,
                          const scene::Scene& scene,
                          const std::map<std::string, skill::ObjectModel>& objects,
                          const GroundingOptions& options) {
  if (!asset.accepted()) Fail(inv, "the skill was rejected at preparation");
  const auto model = objects.find(asset.object_class);
  if (model == objects.end()) Fail(inv, "no object model for \"" + asset.object_class + "\"");
  Context c{inv, asset, scene, model->second, options, "", "", nullptr, nullptr, nullptr};
  c.manipulated_role = RoleOfKind(asset, RoleKind::kManipulated).name;
  c.reference_role = asset.adaptation.goal_anchor;
  c.object_entity = &scene.entity(inv.binding(c.manipulated_role).entity);
  c.reference_entity = &scene.entity(inv.binding(c.reference_role).entity);
  const skill::Role& ref_role = asset.role(c.reference_role);
  if (!ref_role.source_entity) Fail(inv, "the reference role has no source entity in the track");
  c.reference_source = &asset.source_track.entity(*ref_role.source_entity);

  InvocationTargets out;
  out.invocation = inv.id;
  out.asset = asset.id;
  out.bindings = inv.bindings;
  out.arm = inv.arm;
  out.supporting_arm = inv.supporting_arm;
  out.s_lift_end = asset.adaptation.s_lift_end;
  out.s_interaction_start = asset.adaptation.s_interaction_start;
  out.terminal_gripper = inv.terminal_gripper;
  out.horizontal_correction_only = asset.adaptation.online_correction_horizontal_only;
  for (const assembly::Binding& b : inv.bindings) {
    out.consumed.emplace_back(b.entity, scene.entity(b.entity).estimate.revision);
  }
  for (const skill::Phase& ph : asset.phases) {
    out.phases.push_back({ph.name, ProgressOf(asset, ph.first_sample),
                          ProgressOf(asset, ph.last_sample), ph.motion.rule});
  }
  for (const skill::ContactEvent& e : asset.contact_events) {
    const bool support =
        e.kind == ContactEventKind::kSupportBegin || e.kind == ContactEventKind::kSupportEnd;
    skill::ArmChoice arm = inv.arm;
    if (support) {
      if (!inv.supporting_arm)
        Fail(inv, "the skill has support events but no supporting arm is assigned");
      arm = *inv.supporting_arm;
    }
    out.schedule.push_back({e.kind, e.role, arm, ProgressOf(asset, e.sample)});
  }

  // The reference the targets follow: prepared, or (direct, DITTO) the raw reconstructed samples
  // of the transport interval with their own progress and phase.
  std::vector<skill::ReferenceSample> raw;
  if (options.reference != ReferenceMode::kPrepared) {
    for (int k = asset.transport_first_sample; k <= asset.transport_last_sample; ++k) {
      const perception::TrackFrame& f = asset.source_track.frames.at(k);
      skill::ReferenceSample r;
      r.s = asset.ProgressOf(k);
      r.t = f.t;
      r.position = f.position;
      r.rotation = f.rotation;
      r.axis = f.axis;
      r.orientation = f.orientation;
      r.source_sample = k;
      for (std::size_t ph = 0; ph < asset.phases.size(); ++ph) {
        if (k >= asset.phases[ph].first_sample && k <= asset.phases[ph].last_sample) {
          r.phase = static_cast<int>(ph);
        }
      }
      raw.push_back(r);
    }
  }
  const std::vector<skill::ReferenceSample>& ref =
      options.reference == ReferenceMode::kPrepared ? asset.reference : raw;
  const Vector3d object_axis = asset.source_track.object_axis;
  const bool opens =
      std::any_of(asset.effects.begin(), asset.effects.end(),
                  [](const skill::Effect& e) { return e.predicate == skill::Predicate::kOpen; });
  const skill::Phase* contact_phase = nullptr;
  for (const skill::Phase& ph : asset.phases) {
    if (ph.requirements.contact_offset) contact_phase = &ph;
  }
  out.kind = opens           ? TargetKind::kArticulated
             : contact_phase ? TargetKind::kWiping
                             : TargetKind::kRigidTransport;
  if (options.reference != ReferenceMode::kPrepared && out.kind != TargetKind::kRigidTransport) {
    Fail(inv, std::string("reference \"") + ReferenceModeName(options.reference) +
                  "\" applies to rigid transports only");
  }

  // --- object targets ---------------------------------------------------------------------------
  std::vector<Matrix3d> rotations;  // R_WO per sample (a representative where not fully observed)
  if (out.kind == TargetKind::kArticulated) {
    const auto& handle = c.reference_entity->geometry.handle;
    if (!handle)
      Fail(inv, "\"" + c.reference_entity->id + "\" has no handle and hinge to open about");
    std::vector<Vector3d> points;
    for (const auto& r : ref) points.push_back(r.position);
    const Arc arc = FitArc(points);
    Vector3d n = arc.normal;
    const double theta_end =
        SignedAngle(points.front() - arc.centre, points.back() - arc.centre, n);
    if (theta_end < 0) n = -n;
    const double demonstrated = std::abs(theta_end);
    if (demonstrated < 0.05) Fail(inv, "the demonstration does not turn the handle about a hinge");
    const core::SE3 H0 = c.reference_entity->estimate.pose * handle->X_EH;
    const Matrix3d R_E = c.reference_entity->estimate.pose.rotation().matrix();
    const Vector3d axis = (R_E * handle->hinge.axis).normalized();
    const Vector3d pivot = c.reference_entity->estimate.pose * handle->hinge.point;
    for (const auto& r : ref) {
      const double theta = SignedAngle(points.front() - arc.centre, r.position - arc.centre, n) /
                           demonstrated * handle->hinge.open_angle;
      const Matrix3d R = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
      TargetSample s;
      s.s = r.s;
      s.t_source = r.t;
      s.phase = r.phase;
      s.position = pivot + R * (H0.translation() - pivot);
      s.constrained = Constrained::kFull;
      rotations.push_back(R * H0.rotation().matrix());
      s.orientation = Canonical(Quaterniond(rotations.back()));
      s.axis = rotations.back() * object_axis;
      out.samples.push_back(s);
    }
    out.anchors = {out.samples.front().position, out.samples.back().position};
  } else {
    const ReferenceFrames frames = Frames(*c.reference_source, *c.reference_entity);
    const Vector3d a = c.object_entity->estimate.pose.translation();
    // Wiping: generated engagement, strokes and withdrawal, and the transfer ends where they begin.
    std::vector<Vector3d> wipe_positions;
    Matrix3d R_board = Matrix3d::Identity();
    double s_engage = 1.0;
    if (out.kind == TargetKind::kWiping) {
      const skill::ContactOffset& co = *contact_phase->requirements.contact_offset;
      const scene::Entity& board = scene.entity(inv.binding(co.surface_role).entity);
      if (!board.geometry.surface) Fail(inv, "\"" + board.id + "\" has no surface to wipe");
      const core::SE3 S = board.SurfacePose();
      const auto& part = inv.binding(co.surface_role).part;
      const scene::Region region = part
                                       ? board.geometry.surface->region(*part)
                                       : scene::Region{"all", {0, 0}, board.geometry.surface->size};
      const skill::ContactFace& face = c.object.contact(co.face);
      const Matrix3d R_S = S.rotation().matrix();
      const Vector3d n = R_S.col(2), v = R_S.col(1);
      // Felt face against the board (its outward normal into the board), the tool's long side
      // (object x) along the surface's y: strokes run along the surface's x.
      Matrix3d R_WC;
      R_WC.col(2) = -n;
      R_WC.col(0) = v;
      R_WC.col(1) = R_WC.col(2).cross(R_WC.col(0));
      R_board = R_WC * face.X_OC.rotation().matrix().transpose();
      const Vector3d t_OC = face.X_OC.translation();
      // Tool footprint in surface coordinates: object x along surface y, object y along surface x.
      const double half_u = 0.5 * (c.object.size.size() >= 2 ? c.object.size[1] : 0.05);
      const double half_v = 0.5 * (c.object.size.size() >= 1 ? c.object.size[0] : 0.05);
      const double u0 = region.center.x() - 0.5 * region.size.x() + half_u;
      const double u1 = region.center.x() + 0.5 * region.size.x() - half_u;
      std::vector<double> rows;
      if (region.size.y() <= 2 * half_v) {
        rows.push_back(region.center.y());
      } else {
        const double lo = region.center.y() - 0.5 * region.size.y() + half_v;
        const double hi = region.center.y() + 0.5 * region.size.y() - half_v;
        const int count =
            static_cast<int>(std::ceil((hi - lo) / (2 * half_v * options.stroke_overlap))) + 1;
        for (int r = 0; r < count; ++r) rows.push_back(hi - (hi - lo) * r / (count - 1));
      }
      std::vector<Eigen::Vector2d> path;
      for (std::size_t r = 0; r < rows.size(); ++r) {
        const bool forward = r % 2 == 0;
        path.emplace_back(forward ? std::min(u0, u1) : std::max(u0, u1), rows[r]);
        path.emplace_back(forward ? std::max(u0, u1) : std::min(u0, u1), rows[r]);
      }
      std::vector<double> length = {0};
      for (std::size_t i = 1; i < path.size(); ++i)
        length.push_back(length.back() + (path[i] - path[i - 1]).norm());
      auto contact_at = [&](double fraction) {
        const double target = fraction * length.back();
        std::size_t i = 1;
        while (i + 1 < path.size() && length[i] < target) ++i;
        const double seg = length[i] - length[i - 1];
        const double w = seg > 0 ? (target - length[i - 1]) / seg : 0.0;
        const Eigen::Vector2d uv = (1 - w) * path[i - 1] + w * path[i];
        const Vector3d p_C = S * Vector3d(uv.x(), uv.y(), co.offset);
        return Vector3d(p_C - R_board * t_OC);
      };
      // How far the demonstration engaged from and withdrew to, along the board normal.
      const perception::TrackEntity& board_src =
          asset.source_track.entity(*asset.role(co.surface_role).source_entity);
      const core::SE3 S_src =
          board_src.pose * core::SE3::Translation({0, 0, 0.5 * board_src.size.z()});
      const Vector3d n_src = S_src.rotation().matrix().col(2);
      auto source_gap = [&](const skill::ReferenceSample& r) {
        return std::max(0.03, n_src.dot(r.position - S_src.translation()) + t_OC.z());
      };
      const double s_c0 = ProgressOf(asset, contact_phase->first_sample);
      const double s_c1 = ProgressOf(asset, contact_phase->last_sample);
      s_engage = asset.adaptation.s_interaction_start;
      double engage_gap = 0.1, withdraw_gap = 0.1;
      for (const auto& r : ref) {
        if (std::abs(r.s - s_engage) < 1e-12) engage_gap = source_gap(r);
      }
      withdraw_gap = source_gap(ref.back());
      const Vector3d start = contact_at(0.0), end = contact_at(1.0);
      for (const auto& r : ref) {
        if (r.s < s_engage) {
          wipe_positions.push_back(Vector3d::Constant(std::nan("")));
        } else if (r.s <= s_c0) {
          const double u = Smoothstep((r.s - s_engage) / std::max(s_c0 - s_engage, 1e-12));
          wipe_positions.push_back(start + n * engage_gap * (1 - u));
        } else if (r.s <= s_c1) {
          wipe_positions.push_back(contact_at((r.s - s_c0) / std::max(s_c1 - s_c0, 1e-12)));
        } else {
          const double u = Smoothstep((r.s - s_c1) / std::max(1.0 - s_c1, 1e-12));
          wipe_positions.push_back(end + n * withdraw_gap * u);
        }
      }
    }
    // The transport part: the whole interval, or, for wiping, up to the engagement's start.
    const skill::ReferenceSample* last_src = &ref.back();
    for (const auto& r : ref) {
      if (std::abs(r.s - s_engage) < 1e-12) last_src = &r;
    }
    // The release: the final interaction begins where the demonstration's did relative to the
    // reference (turned with the layout), B maps the rest; at the demonstrated height above the
    // reference frame.
    Vector3d g;
    if (out.kind == TargetKind::kWiping) {
      g = wipe_positions[last_src - &ref.front()];
    } else {
      const skill::ReferenceSample* m = &ref.front();
      for (const auto& r : ref) {
        if (std::abs(r.s - asset.adaptation.s_interaction_start) <
            std::abs(m->s - asset.adaptation.s_interaction_start))
          m = &r;
      }
      const LayoutSimilarity L =
          InteractionPreservingLayout(a, frames.now.translation(), ref.front().position,
                                      m->position, frames.source.translation());
      g = a + L.scale * RotZ(L.yaw) * (ref.back().position - ref.front().position);
      g.z() = (frames.now * (frames.source.Inverse() * ref.back().position)).z();
    }
    const double sL = asset.adaptation.s_lift_end / s_engage;
    const double sI = asset.adaptation.s_interaction_start / s_engage;
    const EndpointCorrection correction(a, g, ref.front().position, last_src->position, sL,
                                        out.kind == TargetKind::kWiping ? 1.0 : sI);
    // DITTO: the demonstration moved rigidly — its start onto the object, turned so that its
    // start-to-end direction points at g; no scaling, no endpoint correction.
    const bool ditto = options.reference == ReferenceMode::kDitto;
    double ditto_yaw = 0;
    if (ditto) {
      const Vector3d demo = ref.back().position - ref.front().position;
      ditto_yaw = std::atan2((g - a).y(), (g - a).x()) - std::atan2(demo.y(), demo.x());
    }
    const Matrix3d R_layout = RotZ(ditto ? ditto_yaw : correction.yaw());
    const Vector3d axis0 =
        ref.front().axis ? Vector3d(R_layout * *ref.front().axis) : Vector3d::UnitZ();
    const Matrix3d R_start = StartRotation(c, axis0);
    std::optional<Matrix3d> R_src0;
    if (ref.front().orientation) R_src0 = ref.front().orientation->normalized().toRotationMatrix();
    Matrix3d R_carry = R_start;  // carried through samples without an orientation
    for (std::size_t k = 0; k < ref.size(); ++k) {
      const skill::ReferenceSample& r = ref[k];
      TargetSample s;
      s.s = r.s;
      s.t_source = r.t;
      s.phase = r.phase;
      const bool wiping_part = out.kind == TargetKind::kWiping && r.s >= s_engage;
      if (wiping_part) {
        s.position = wipe_positions[k];
        s.constrained = Constrained::kFull;
        R_carry = R_board;
      } else {
        const double s_local = r.s / s_engage;
        s.position = ditto ? Vector3d(a + R_layout * (r.position - ref.front().position))
                           : correction.Apply(s_local, r.position);
        const double w = ditto ? 1.0 : correction.Weight(s_local);
        if (r.orientation && R_src0) {
          // From where the object starts toward the layout-turned (or board) orientation.
          const Matrix3d R_src = r.orientation->normalized().toRotationMatrix();
          const Quaterniond from(R_start * R_src0->transpose() * R_src);
          const Quaterniond to(out.kind == TargetKind::kWiping ? R_board
                                                               : Matrix3d(R_layout * R_src));
          R_carry = from.slerp(w, to).toRotationMatrix();
          s.constrained = Constrained::kFull;
        } else if (r.axis) {
          const Vector3d axis = R_layout * *r.axis;
          R_carry = Align(R_carry * object_axis, axis) * R_carry;
          s.constrained = Constrained::kAxis;
        } else {
          s.constrained = Constrained::kNone;  // unobserved: stays unspecified
        }
      }
      if (s.constrained == Constrained::kFull) s.orientation = Canonical(Quaterniond(R_carry));
      if (s.constrained != Constrained::kNone) s.axis = (R_carry * object_axis).normalized();
      rotations.push_back(R_carry);
      out.samples.push_back(s);
    }
    if (out.kind == TargetKind::kRigidTransport && !ditto) {
      KeepSetDownClear(c, scene, a, ref.back().position, asset.adaptation.s_interaction_start,
                       &out);
      g = out.samples.back().position;
    }
    out.anchors = {a, out.kind == TargetKind::kWiping || ditto ? out.samples.back().position : g};
  }
  out.samples.front().s = 0.0;
  out.samples.back().s = 1.0;

  // --- TCP targets ------------------------------------------------------------------------------
  double s_support_begin = 2, s_support_end = -1;
  for (const ScheduleEvent& e : out.schedule) {
    if (e.kind == ContactEventKind::kSupportBegin) s_support_begin = e.s;
    if (e.kind == ContactEventKind::kSupportEnd) s_support_end = e.s;
  }
  std::optional<core::SE3> support_tcp;
  if (asset.support && inv.supporting_arm) {
    const scene::Entity& support_entity = scene.entity(inv.binding(asset.support->role).entity);
    support_tcp = support_entity.estimate.pose * asset.support->X_SE;
  }
  for (std::size_t k = 0; k < out.samples.size(); ++k) {
    TargetSample& s = out.samples[k];
    s.tcp.push_back(TcpFrom(s, rotations[k], asset.grasp_X_OE, object_axis, inv.arm, true));
    if (support_tcp && s.s >= s_support_begin - 1e-12 && s.s <= s_support_end + 1e-12) {
      ArmTarget t;
      t.arm = *inv.supporting_arm;
      t.position = support_tcp->translation();
      t.constrained = Constrained::kFull;
      t.orientation = Canonical(support_tcp->rotation().ToQuaternion());
      t.gripper_closed = true;
      s.tcp.push_back(t);
    }
  }
  out.grasp_approach = (rotations.front() * asset.grasp_approach).normalized();
  out.grasp_X_OE = asset.grasp_X_OE;
  out.object_axis = object_axis.normalized();
  return out;
}

}  // namespace

const char* ReferenceModeName(ReferenceMode mode) {
  switch (mode) {
    case ReferenceMode::kPrepared:
      return "prepared";
    case ReferenceMode::kDirect:
      return "direct";
    case ReferenceMode::kDitto:
      return "ditto";
  }
  return "?";
}

ReferenceMode ParseReferenceMode(std::string_view name) {
  for (ReferenceMode m :
       {ReferenceMode::kPrepared, ReferenceMode::kDirect, ReferenceMode::kDitto}) {
    if (name == ReferenceModeName(m)) return m;
  }
  throw Error("unknown reference \"" + std::string(name) + "\" (prepared, direct, ditto)");
}

InvocationTargets CompileInvocation(const assembly::Invocation& inv, const skill::SkillAsset& asset,
                                    const scene::Scene& scene,
                                    const std::map<std::string, skill::ObjectModel>& objects,
                                    const GroundingOptions& options) {
  try {
    return Compile(inv, asset, scene, objects, options);
  } catch (const Error& e) {
    // Errors from below (a missing entity, region or role) are named after the invocation too.
    if (std::string_view(e.what()).starts_with("grounding invocation ")) throw;
    Fail(inv, e.what());
  }
}

Targets CompileSequence(const assembly::Sequence& sequence, const scene::Scene& scene,
                        const std::map<std::string, skill::ObjectModel>& objects,
                        const GroundingOptions& options) {
  Targets t;
  t.format = kTargetsFormat;
  for (const assembly::Invocation& inv : sequence.invocations) {
    const skill::SkillAsset asset = skill::LoadAcceptedSkillAsset(inv.asset_file);
    if (asset.id != inv.asset) {
      Fail(inv, inv.asset_file + " holds skill \"" + asset.id + "\", not the sequence's \"" +
                    inv.asset + "\"");
    }
    t.invocations.push_back(CompileInvocation(inv, asset, scene, objects, options));
  }
  return t;
}

RetargetResult Retarget(const InvocationTargets& targets, double s_b,
                        const Eigen::Vector2d& delta) {
  SAKI_THROW_UNLESS(std::isfinite(s_b) && delta.allFinite(),
                    "Retarget: boundary and shift must be finite");
  RetargetResult r{targets, 0, s_b >= targets.s_interaction_start};
  for (TargetSample& s : r.targets.samples) {
    const double w = RetargetWeight(targets.s_lift_end, targets.s_interaction_start, s_b, s.s);
    if (w <= 0) continue;
    const Vector3d shift(w * delta.x(), w * delta.y(), 0.0);
    s.position += shift;
    for (ArmTarget& t : s.tcp) {
      if (!targets.supporting_arm || t.arm != *targets.supporting_arm) t.position += shift;
    }
    ++r.changed_samples;
  }
  r.targets.anchors.g += Vector3d(delta.x(), delta.y(), 0.0);
  return r;
}

}  // namespace saki::grounding

#include "skill/heuristic_proposer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/error.h"
#include "skill/candidate.h"
#include "skill/demo_track.h"

namespace saki::skill {
namespace {

using Eigen::Vector3d;
using perception::ObjectTrack;
using perception::TrackEntity;

struct TaskSpec {
  std::string task;
  std::string object_class;
  std::string grasp;
  std::string destination_role;
  std::vector<std::string> destination_classes;
  Predicate effect;
  GripperIntent terminal;
  bool upright;  // orientation held through lift, transfer and placement
};

const std::vector<TaskSpec>& Specs() {
  static const std::vector<TaskSpec> specs = {
      {"can_disposal",
       "can",
       "side",
       "container",
       {"bin"},
       Predicate::kIn,
       GripperIntent::kRelease,
       true},
      {"tape_placement",
       "tape",
       "rim",
       "container",
       {"basket"},
       Predicate::kIn,
       GripperIntent::kRelease,
       true},
      {"wiping",
       "eraser",
       "top",
       "board",
       {"board", "whiteboard"},
       Predicate::kWiped,
       GripperIntent::kHold,
       false},
      {"pouring",
       "cup",
       "side",
       "vessel",
       {"tray", "kettle"},
       Predicate::kPoured,
       GripperIntent::kRelease,
       true},
  };
  return specs;
}

const TaskSpec& SpecOf(const std::string& task) {
  for (const TaskSpec& s : Specs()) {
    if (s.task == task) return s;
  }
  std::string known;
  for (const TaskSpec& s : Specs()) known += (known.empty() ? "" : ", ") + s.task;
  throw Error("heuristic proposer: unknown task \"" + task + "\" (known: " + known + ")");
}

[[noreturn]] void Fail(const std::string& task, const std::string& what) {
  throw Error("heuristic proposer (" + task + "): " + what);
}

// Centred moving average over ±2 samples (unbiased on linear trends).
std::vector<double> Smooth(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    const std::size_t a = k >= 2 ? k - 2 : 0, b = std::min(v.size() - 1, k + 2);
    double sum = 0;
    for (std::size_t j = a; j <= b; ++j) sum += v[j];
    out[k] = sum / static_cast<double>(b - a + 1);
  }
  return out;
}

std::vector<Vector3d> Positions(const ObjectTrack& track, int first, int last) {
  std::vector<Vector3d> p;
  for (int k = first; k <= last; ++k) p.push_back(track.frames[k].position);
  return p;
}

Vector3d MeanPosition(const ObjectTrack& track, std::size_t from, std::size_t to) {
  Vector3d sum = Vector3d::Zero();
  for (std::size_t k = from; k <= to; ++k) sum += track.frames[k].position;
  return sum / static_cast<double>(to - from + 1);
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

Vector3d MedianPosition(const ObjectTrack& track, std::size_t from, std::size_t to) {
  std::array<std::vector<double>, 3> c;
  for (std::size_t k = from; k <= to; ++k) {
    for (int a = 0; a < 3; ++a) c[a].push_back(track.frames[k].position[a]);
  }
  return {Median(c[0]), Median(c[1]), Median(c[2])};
}

// First time after index `from` at which series v crosses `level` upward (or downward), linearly
// interpolated between samples; nullopt if it never does.
std::optional<double> Crossing(const std::vector<double>& t, const std::vector<double>& v,
                               std::size_t from, double level, bool upward) {
  for (std::size_t k = std::max<std::size_t>(from, 1); k < v.size(); ++k) {
    const bool before = upward ? v[k - 1] < level : v[k - 1] > level;
    const bool after = upward ? v[k] >= level : v[k] <= level;
    if (before && after) {
      const double w = (level - v[k - 1]) / (v[k] - v[k - 1]);
      return t[k - 1] + w * (t[k] - t[k - 1]);
    }
  }
  return std::nullopt;
}

std::size_t NearestSample(const std::vector<double>& t, double time) {
  const auto it = std::lower_bound(t.begin(), t.end(), time);
  if (it == t.begin()) return 0;
  if (it == t.end()) return t.size() - 1;
  const std::size_t k = static_cast<std::size_t>(it - t.begin());
  return time - t[k - 1] < t[k] - time ? k - 1 : k;
}

const TrackEntity& Destination(const ObjectTrack& track, const TaskSpec& spec) {
  for (const TrackEntity& e : track.entities) {
    for (const std::string& c : spec.destination_classes) {
      if (e.class_name == c) return e;
    }
  }
  std::string classes;
  for (const auto& c : spec.destination_classes) classes += (classes.empty() ? "" : " or ") + c;
  Fail(spec.task, "the track has no static entity of class " + classes);
}

std::string Seconds(double t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f s", t);
  return buf;
}

constexpr const char* kWipingContact = "felt";  // the eraser's contact face (object model)
// A run of frames is turned when that brings the contact face this much nearer the surface.
constexpr double kHalfTurnMargin = 0.01;  // [m]

}  // namespace

std::vector<std::string> HeuristicTasks() {
  std::vector<std::string> names;
  for (const TaskSpec& s : Specs()) names.push_back(s.task);
  return names;
}

Proposal ProposeHeuristic(const ObjectTrack& track, const std::string& task,
                          const std::map<std::string, ObjectModel>& objects) {
  const TaskSpec& spec = SpecOf(task);
  const auto model_it = objects.find(spec.object_class);
  if (model_it == objects.end()) {
    Fail(task, "no object model for class \"" + spec.object_class + "\" (--objects)");
  }
  const ObjectModel& model = model_it->second;
  if (track.object_class != spec.object_class) {
    Fail(task, "the track's object is a \"" + track.object_class + "\", the task manipulates a \"" +
                   spec.object_class + "\"");
  }
  const std::size_t n = track.frames.size();
  if (n < 30) Fail(task, "the track is too short (" + std::to_string(n) + " samples)");
  std::vector<double> t(n), z(n);
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = track.frames[k].t;
    z[k] = track.frames[k].position.z();
  }
  const double h = TaskClearance(task);
  std::string notes;

  // --- attach: the departure from rest -----------------------------------------------------------
  std::size_t rest_n = 0;
  while (rest_n < n && t[rest_n] - t[0] < 0.3) ++rest_n;
  rest_n = std::max<std::size_t>(rest_n, 5);
  const Vector3d p_rest = MedianPosition(track, 0, rest_n - 1);
  std::vector<double> dist(n);
  for (std::size_t k = 0; k < n; ++k) dist[k] = (track.frames[k].position - p_rest).norm();
  std::size_t k_far = 0;
  while (k_far < n && dist[k_far] < 0.03) ++k_far;
  if (k_far == n) Fail(task, "the object never moves 3 cm from where it rests");
  const Vector3d dir = (track.frames[k_far].position - p_rest).normalized();
  std::vector<double> along(n);
  for (std::size_t k = 0; k < n; ++k) along[k] = (track.frames[k].position - p_rest).dot(dir);
  const auto t_attach = Crossing(t, Smooth(along), 0, kMovedDistance, true);
  if (!t_attach) Fail(task, "no motion onset found");

  // --- lift end: clearance reached ---------------------------------------------------------------
  const std::vector<double> z_smooth = Smooth(z);
  const std::size_t k_attach = NearestSample(t, *t_attach);
  const auto t_lift = Crossing(t, z_smooth, k_attach, p_rest.z() + h, true);
  if (!t_lift) {
    Fail(task, "the object never rises " + std::to_string(h) + " m above its rest height");
  }
  // The first sample at or after the crossing, so the lift phase really reaches the clearance.
  const std::size_t k_lift =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), *t_lift) - t.begin());

  // --- final-interaction start
  // ---------------------------------------------------------------------
  const TrackEntity& destination = Destination(track, spec);
  std::optional<double> t_interaction, t_contact_begin, t_contact_end, t_upright;
  std::size_t search_stop_from = 0;  // where the final hold search starts
  if (task == "can_disposal" || task == "tape_placement") {
    const double r = 0.5 * std::min(destination.size.x(), destination.size.y());
    std::vector<double> horizontal(n);
    for (std::size_t k = 0; k < n; ++k) {
      horizontal[k] = (track.frames[k].position - destination.pose.translation()).head<2>().norm();
    }
    t_interaction = Crossing(t, Smooth(horizontal), k_lift, r, false);
    if (!t_interaction) Fail(task, "the object never comes over the " + destination.class_name);
    search_stop_from = NearestSample(t, *t_interaction);
  } else if (task == "wiping") {
    const ContactFace& face = model.contact(kWipingContact);
    const Vector3d normal = destination.pose.rotation().matrix().col(2);
    const Vector3d surface = destination.pose * Vector3d(0, 0, 0.5 * destination.size.z());
    std::vector<double> gap(n, 1.0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& f = track.frames[k];
      if (!f.orientation) {
        gap[k] = k > 0 ? gap[k - 1] : 1.0;
        continue;
      }
      const Vector3d p_face = f.position + f.orientation->normalized() * face.X_OC.translation();
      gap[k] = normal.dot(p_face - surface);
    }
    const std::vector<double> gap_smooth = Smooth(gap);
    t_interaction = Crossing(t, gap_smooth, k_lift, kBoardApproachDistance, false);
    if (!t_interaction) Fail(task, "the eraser never comes close to the board");
    // Contact: the face comes within kContactDistance of the plane, sweeps, and leaves it.
    const std::size_t k_i = NearestSample(t, *t_interaction);
    t_contact_begin = Crossing(t, gap_smooth, k_i, kContactDistance, false);
    if (!t_contact_begin) Fail(task, "the eraser never touches the board");
    t_contact_end =
        Crossing(t, gap_smooth, NearestSample(t, *t_contact_begin) + 1, kContactDistance, true);
    if (!t_contact_end) Fail(task, "the eraser never leaves the board");
    search_stop_from = NearestSample(t, *t_contact_end);
  } else {  // pouring: the axis tilts over and comes back
    std::size_t k_max = 0;
    double max_tilt = 0;
    std::vector<double> angle(n, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      // Frames without an axis (unobserved) hold the last tilt seen, not upright.
      if (track.frames[k].axis) {
        angle[k] = std::acos(std::clamp(track.frames[k].axis->z(), -1.0, 1.0));
      } else if (k > 0) {
        angle[k] = angle[k - 1];
      }
      if (angle[k] > max_tilt) {
        max_tilt = angle[k];
        k_max = k;
      }
    }
    if (max_tilt < 0.5) Fail(task, "the cup never tilts more than 30 degrees");
    const std::vector<double> angle_smooth = Smooth(angle);
    // The onset is the last time the tilt rises through the threshold before the pour's peak
    // (a recovered track's axis can flicker past 5° during the transfer).
    t_interaction.reset();
    for (std::size_t k = k_max; k >= std::max<std::size_t>(k_lift, 1); --k) {
      if (angle_smooth[k - 1] < kTiltedAngle && angle_smooth[k] >= kTiltedAngle) {
        t_interaction = Crossing(t, angle_smooth, k, kTiltedAngle, true);
        break;
      }
    }
    if (!t_interaction) Fail(task, "no tilt onset found");
    t_upright = Crossing(t, angle_smooth, k_max, kTiltedAngle, false);
    if (!t_upright) Fail(task, "the cup never returns upright");
    search_stop_from = NearestSample(t, *t_upright);
  }

  // --- end of transport: the motion stops, before release
  // ------------------------------------------- The hold ends where the object is let go and drops
  // (falling fast right after being held still), or with the track. The stop is where the arrival
  // at the hold comes within kMovedDistance of it.
  auto velocity = [&](std::size_t k, std::size_t half) {
    const std::size_t lo = k >= half ? k - half : 0, hi = std::min(n - 1, k + half);
    return FitVelocity({t.begin() + lo, t.begin() + hi + 1},
                       Positions(track, static_cast<int>(lo), static_cast<int>(hi)));
  };
  std::size_t hold_end = n - 1;
  for (std::size_t k = n - 1; k > search_stop_from; --k) {
    if (velocity(k, 1).z() >= -0.4) continue;  // the latest fast descent
    std::size_t k0 = k;
    while (k0 > search_stop_from && velocity(k0 - 1, 1).z() < -0.1) --k0;
    // Held still just before (5-sample speeds over the 0.27 s before the descent).
    // A drop falls straight down; a hand placing the object also moves it sideways.
    std::size_t k_end = k;
    while (k_end + 1 < n && velocity(k_end + 1, 1).z() < -0.1) ++k_end;
    const bool straight_down =
        (track.frames[k_end].position - track.frames[k0].position).head<2>().norm() < 0.02;
    bool held = straight_down && k0 >= search_stop_from + 8;
    for (std::size_t j = k0 >= 6 ? k0 - 6 : 0; j + 2 < k0 && held; ++j)
      held = velocity(j, 2).norm() < 0.15;
    if (held) hold_end = k0 - 1;  // a release drop; otherwise a hand movement, still in the hold
    break;
  }
  // A drop the camera did not see (the object fell behind a container's wall or the hand): the
  // last unmeasured run of frames across which the object ends ≥ 3 cm lower, straight down, after
  // being held still. Recovery bridges such a gap by interpolation, too slowly to read as a fall.
  if (hold_end == n - 1) {
    for (std::size_t k = n - 1; k > search_stop_from + 8; --k) {
      if (track.frames[k].measured || !track.frames[k - 1].measured) continue;
      std::size_t last = k;  // the gap is [k, last]
      while (last + 1 < n && !track.frames[last + 1].measured) ++last;
      if (last + 1 >= n) continue;
      const Vector3d before = track.frames[k - 1].position, after = track.frames[last + 1].position;
      const bool fell = before.z() - after.z() > 0.03 && (after - before).head<2>().norm() < 0.02;
      bool held = fell;
      for (std::size_t j = k >= 6 ? k - 6 : 0; j + 2 < k && held; ++j)
        held = velocity(j, 2).norm() < 0.15;
      if (held) {
        hold_end = k - 1;
        break;
      }
      if (fell) break;  // moved while falling: the latest descent is not a release
    }
  }
  if (hold_end < search_stop_from + 6)
    Fail(task, "the object never comes to rest after the final interaction");
  const Vector3d p_hold = MedianPosition(track, hold_end - 5, hold_end);
  // The direction it arrived from: toward where it was 3 cm away (5-sample means, past tremor).
  auto mean_position = [&](std::size_t k) {
    return MeanPosition(track, k >= 2 ? k - 2 : 0, std::min(n - 1, k + 2));
  };
  std::size_t k_in = hold_end;
  while (k_in > 0 && (mean_position(k_in) - p_hold).norm() < 0.03) --k_in;
  const Vector3d dir_in = (mean_position(k_in) - p_hold).normalized();
  std::vector<double> approach(n);
  for (std::size_t k = 0; k < n; ++k) approach[k] = (track.frames[k].position - p_hold).dot(dir_in);
  const std::vector<double> approach_smooth = Smooth(approach);
  std::size_t k_last = hold_end;
  while (k_last > 0 && approach_smooth[k_last] <= kMovedDistance) --k_last;
  const auto t_settle = Crossing(t, approach_smooth, k_last, kMovedDistance, false);
  if (!t_settle) {
    Fail(task,
         "no arrival at the final position found (hold ends at " + Seconds(t[hold_end]) + ")");
  }
  const double t_stop = *t_settle;

  // --- the proposal
  // -------------------------------------------------------------------------------
  const int A = static_cast<int>(k_attach), L = static_cast<int>(k_lift);
  const int I = static_cast<int>(NearestSample(t, *t_interaction));
  const int S = static_cast<int>(NearestSample(t, t_stop));
  std::vector<int> bounds = {A, L, I};
  if (t_contact_begin) {
    // The wipe keeps only samples inside the estimated contact: the first at or after it begins,
    // the last at or before it ends.
    const auto first = std::lower_bound(t.begin(), t.end(), *t_contact_begin);
    const auto last = std::upper_bound(t.begin(), t.end(), *t_contact_end);
    bounds.push_back(static_cast<int>(first - t.begin()));
    bounds.push_back(static_cast<int>(last - t.begin()) - 1);
  }
  if (t_upright) bounds.push_back(static_cast<int>(NearestSample(t, *t_upright)));
  bounds.push_back(S);
  for (std::size_t i = 1; i < bounds.size(); ++i) {
    if (bounds[i] <= bounds[i - 1]) {
      Fail(task, "phase boundaries out of order (samples " + std::to_string(bounds[i - 1]) + ", " +
                     std::to_string(bounds[i]) + "): the track does not read as " + task);
    }
  }
  Proposal p;
  p.format = kProposalFormat;
  p.task = task;
  p.object_class = spec.object_class;
  p.grasp = spec.grasp;
  p.roles = {
      {"object", RoleKind::kManipulated, {spec.object_class}, track.object_id},
      {spec.destination_role, RoleKind::kReference, spec.destination_classes, destination.id}};
  p.transport_first_sample = A;
  p.transport_last_sample = S;
  const Clearance clearance{h};
  auto protected_phase = [&](std::string name, int first, int last) {
    Phase ph;
    ph.name = std::move(name);
    ph.first_sample = first;
    ph.last_sample = last;
    ph.motion.rule = MotionRule::kProtected;
    ph.permitted_changes = {PermittedChange::kTiming};
    return ph;
  };
  Phase lift = protected_phase("lift", A, L);
  lift.requirements.clearance = clearance;
  lift.requirements.hold_orientation = spec.upright;
  p.phases.push_back(lift);

  Phase transfer;
  transfer.name = "transfer";
  transfer.first_sample = L;
  transfer.last_sample = I;
  transfer.motion.rule = MotionRule::kAdjustable;
  transfer.motion.law = InterpolationLaw::kPchip;
  transfer.motion.max_deviation = 0.35;
  // Control points: the lift end; a point continuing its momentum for 0.15 s (so velocity stays
  // continuous at the junction); the clearance apex — the highest point of the demonstrated
  // transfer, put on the chord between its ends (which removes the detour) and no lower than
  // either end; a point leading into the final interaction with its momentum; its start.
  const int momentum = std::clamp(
      (I - L) / 6, 1, static_cast<int>(std::lround(0.15 / ((t[n - 1] - t[0]) / (n - 1)))));
  std::vector<ControlPoint> cps = {{L, track.frames[L].position}};
  const Vector3d v_lift =
      FitVelocity({t.begin() + std::max(A, L - kVelocityWindow + 1), t.begin() + L + 1},
                  Positions(track, std::max(A, L - kVelocityWindow + 1), L));
  const int I_next_end = std::min<int>(I + kVelocityWindow - 1, static_cast<int>(n) - 1);
  const Vector3d v_final =
      FitVelocity({t.begin() + I, t.begin() + I_next_end + 1}, Positions(track, I, I_next_end));
  const bool room = I - L >= 4 * momentum + 4;
  if (room)
    cps.push_back({L + momentum, track.frames[L].position + v_lift * (t[L + momentum] - t[L])});
  // The apex, if the demonstrated transfer peaks inside it (not at either end).
  int apex = L;
  for (int k = L + 1; k < I; ++k) {
    if (z_smooth[k] > z_smooth[apex]) apex = k;
  }
  const int apex_lo = room ? L + 2 * momentum : L + 2, apex_hi = room ? I - 2 * momentum : I - 2;
  if (apex >= apex_lo && apex <= apex_hi) {
    const double w = (t[apex] - t[L]) / (t[I] - t[L]);
    Vector3d q = (1 - w) * track.frames[L].position + w * track.frames[I].position;
    q.z() = std::max({z_smooth[apex], cps.back().position.z(), track.frames[I].position.z()});
    cps.push_back({apex, q});
  }
  if (room)
    cps.push_back({I - momentum, track.frames[I].position - v_final * (t[I] - t[I - momentum])});
  cps.push_back({I, track.frames[I].position});
  transfer.motion.control_points = cps;
  transfer.requirements.hold_orientation = spec.upright;
  transfer.permitted_changes = {PermittedChange::kPath, PermittedChange::kTiming,
                                PermittedChange::kApproach, PermittedChange::kCameraHeading};
  p.phases.push_back(transfer);

  if (task == "wiping") {
    const int C0 = bounds[3], C1 = bounds[4];
    p.phases.push_back(protected_phase("engage", I, C0));
    Phase wipe = protected_phase("wipe", C0, C1);
    wipe.requirements.follow_source_orientation = true;
    wipe.requirements.contact_offset = ContactOffset{"felt", spec.destination_role, 0.0, 0.01};
    p.phases.push_back(wipe);
    p.phases.push_back(protected_phase("withdraw", C1, S));
  } else if (task == "pouring") {
    const int U = bounds[3];
    Phase pour = protected_phase("pour", I, U);
    pour.requirements.follow_source_orientation = true;
    p.phases.push_back(pour);
    Phase place = protected_phase("place", U, S);
    place.requirements.hold_orientation = true;
    p.phases.push_back(place);
  } else {
    Phase final = protected_phase("final_interaction", I, S);
    final.requirements.hold_orientation = true;
    final.permitted_changes.push_back(PermittedChange::kDestinationHeight);
    p.phases.push_back(final);
  }
  p.contact_events.push_back({ContactEventKind::kAttach, "object", ArmChoice::kAny, A});
  if (spec.terminal == GripperIntent::kRelease) {
    p.contact_events.push_back({ContactEventKind::kRelease, "object", ArmChoice::kAny, S});
  }
  p.adaptation = {L, I, "object", spec.destination_role, true};
  if (spec.effect == Predicate::kWiped) {
    p.effects = {{Predicate::kWiped, {spec.destination_role}}};
  } else {
    p.effects = {{spec.effect, {"object", spec.destination_role}}};
  }
  p.terminal_gripper = spec.terminal;
  notes = "heuristic: attach " + Seconds(*t_attach) + ", lift end (" + std::to_string(h) +
          " m clearance) " + Seconds(*t_lift) + ", final interaction " + Seconds(*t_interaction);
  if (t_contact_begin)
    notes += ", contact " + Seconds(*t_contact_begin) + "–" + Seconds(*t_contact_end);
  if (t_upright) notes += ", upright " + Seconds(*t_upright);
  notes += ", stop " + Seconds(t_stop) + "; transfer regenerated by PCHIP through " +
           std::to_string(cps.size()) + " control points";
  p.notes = notes;
  return p;
}

}  // namespace saki::skill

namespace saki::skill {

perception::ObjectTrack TurnContactFaceToDestination(
    const perception::ObjectTrack& track, const std::string& task,
    const std::map<std::string, ObjectModel>& objects, std::string* notes) {
  if (task != "wiping") return track;
  const TaskSpec& spec = SpecOf(task);
  const auto model_it = objects.find(spec.object_class);
  if (model_it == objects.end() || track.object_class != spec.object_class) return track;
  const ObjectModel& model = model_it->second;
  if (model.shape != ShapeKind::kBox) return track;
  const bool has_destination =
      std::any_of(track.entities.begin(), track.entities.end(), [&](const TrackEntity& e) {
        return std::find(spec.destination_classes.begin(), spec.destination_classes.end(),
                         e.class_name) != spec.destination_classes.end();
      });
  if (!has_destination) return track;  // the proposer says what is missing
  const Vector3d c_O = model.contact(kWipingContact).X_OC.translation();
  const TrackEntity& destination = Destination(track, spec);
  const Vector3d normal = destination.pose.rotation().matrix().col(2);
  const Vector3d surface = destination.pose * Vector3d(0, 0, 0.5 * destination.size.z());
  // The contact point's distance from the surface plane with the object at rotation R.
  auto Gap = [&](const perception::TrackFrame& f, const Eigen::Matrix3d& R) {
    return std::abs(normal.dot(f.position + R * c_O - surface));
  };
  // The two half turns that move the face to the opposite side (about the object's axes across
  // the face's normal); they differ by a half turn about the normal.
  const Vector3d n_O = model.contact(kWipingContact).X_OC.rotation().matrix().col(2);
  const Vector3d across = n_O.unitOrthogonal();
  const std::array<Eigen::Matrix3d, 2> flips = {
      Eigen::AngleAxisd(M_PI, across).toRotationMatrix(),
      Eigen::AngleAxisd(M_PI, n_O.cross(across)).toRotationMatrix()};
  perception::ObjectTrack out = track;
  std::optional<Eigen::Matrix3d> before;  // the last orientation before the run
  for (std::size_t k = 0; k < out.frames.size();) {
    if (!out.frames[k].orientation) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < out.frames.size() && out.frames[end].orientation) ++end;
    double kept = 1e9, turned = 1e9;
    for (std::size_t j = k; j < end; ++j) {
      const Eigen::Matrix3d R = out.frames[j].orientation->toRotationMatrix();
      kept = std::min(kept, Gap(out.frames[j], R));
      turned = std::min(turned, Gap(out.frames[j], R * flips[0]));
    }
    if (turned <= kBoardApproachDistance && turned + kHalfTurnMargin < kept) {
      // The half turn whose first frame lies nearer the orientation before the run.
      const Eigen::Matrix3d first = out.frames[k].orientation->toRotationMatrix();
      const Eigen::Matrix3d* flip = &flips[0];
      if (before && Eigen::AngleAxisd(before->transpose() * first * flips[1]).angle() <
                        Eigen::AngleAxisd(before->transpose() * first * flips[0]).angle()) {
        flip = &flips[1];
      }
      for (std::size_t j = k; j < end; ++j) {
        out.frames[j].orientation =
            Eigen::Quaterniond(out.frames[j].orientation->toRotationMatrix() * *flip).normalized();
        if (out.frames[j].axis) out.frames[j].axis = *out.frames[j].orientation * Vector3d::UnitZ();
      }
      if (notes) {
        char buf[160];
        std::snprintf(buf, sizeof(buf),
                      "%sframes %.3f-%.3f s turned by a half turn (the %s face toward the %s)",
                      notes->empty() ? "" : "; ", out.frames[k].t, out.frames[end - 1].t,
                      kWipingContact, destination.class_name.c_str());
        *notes += buf;
      }
    }
    before = out.frames[end - 1].orientation->toRotationMatrix();
    k = end;
  }
  return out;
}

}  // namespace saki::skill

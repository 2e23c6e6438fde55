#include "skill/demo_track.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <random>

#include "core/error.h"

namespace saki::skill {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using perception::ObjectTrack;
using perception::RotationObserved;
using perception::TrackEntity;
using perception::TrackFrame;

constexpr double kPi = std::numbers::pi;
constexpr double kRate = 30.0;                   // [Hz]
constexpr double kTremor = 0.003;                // [m] σ per axis while held
constexpr double kNoise = 0.001;                 // [m] σ measurement noise
constexpr double kAngleNoise = 1.5 * kPi / 180;  // [rad] σ
constexpr double kGravity = 9.81;

// Minimum-jerk profile 10u³ − 15u⁴ + 6u⁵ on u ∈ [0, 1].
double MinJerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 + u * (-15 + 6 * u));
}

struct Move {  // a position submovement: adds D · MinJerk((t − t0)/T)
  double t0, T;
  Vector3d D;
};
struct Turn {  // a rotation submovement about a world axis
  double t0, T;
  Vector3d axis;
  double angle;
};

// A scripted demonstration: position as overlapping submovements, rotation as turns; `pivot`
// turns rotate the object about a point (the cup's lip) instead of its origin.
struct Script {
  Vector3d p0 = Vector3d::Zero();
  Matrix3d R0 = Matrix3d::Identity();
  std::vector<Move> moves;
  std::vector<Turn> turns;
  Vector3d lip_offset =
      Vector3d::Zero();  // world vector from the pivot to the object origin, upright
  bool turns_about_lip = false;

  Matrix3d RelativeRotation(double t) const {
    Matrix3d R = Matrix3d::Identity();
    for (const Turn& turn : turns) {
      R = Eigen::AngleAxisd(turn.angle * MinJerk((t - turn.t0) / turn.T), turn.axis)
              .toRotationMatrix() *
          R;
    }
    return R;
  }
  Vector3d Position(double t) const {
    Vector3d p = p0;
    for (const Move& m : moves) p += m.D * MinJerk((t - m.t0) / m.T);
    if (turns_about_lip) p += (RelativeRotation(t) - Matrix3d::Identity()) * lip_offset;
    return p;
  }
  Matrix3d Rotation(double t) const { return RelativeRotation(t) * R0; }
  double End() const {
    double end = 0;
    for (const Move& m : moves) end = std::max(end, m.t0 + m.T);
    for (const Turn& r : turns) end = std::max(end, r.t0 + r.T);
    return end;
  }
};

double HoldsFrom(const std::function<bool(double)>& f, double from, double to);

// When the motion ending at `end` comes within kMovedDistance of its final position for good.
double SettledAt(const Script& s, double end) {
  const Vector3d final_position = s.Position(end);
  return HoldsFrom(
      [&](double t) { return (s.Position(t) - final_position).norm() <= kMovedDistance; }, end - 10,
      end);
}

// First time in [from, to] at which f(t) becomes true (fine scan, then bisection).
double FirstTime(const std::function<bool(double)>& f, double from, double to) {
  const double step = 1e-3;
  for (double t = from; t <= to; t += step) {
    if (f(t)) {
      double lo = t - step, hi = t;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) ? hi : lo) = mid;
      }
      return hi;
    }
  }
  throw Error("demo generator: an expected event never happened (internal error)");
}

// The time after which f(t) holds up to `to`: scanning back from `to` to the last failure.
double HoldsFrom(const std::function<bool(double)>& f, double from, double to) {
  const double step = 1e-3;
  for (double t = to; t >= from; t -= step) {
    if (!f(t)) {
      double lo = t, hi = t + step;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) ? hi : lo) = mid;
      }
      return hi;
    }
  }
  return from;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : rng_(seed) {}
  double U(double a, double b) { return std::uniform_real_distribution<>(a, b)(rng_); }
  double N(double sigma) { return std::normal_distribution<>(0.0, sigma)(rng_); }
  double Speed() { return U(0.6, 1.4); }  // ±40 % duration factors
  Vector3d RandomUnit() {
    Vector3d v(N(1), N(1), N(1));
    return v.normalized();
  }

 private:
  std::mt19937_64 rng_;
};

// Band-limited hand tremor: four sinusoids per axis at 8–12 Hz, σ = kTremor per axis.
struct Tremor {
  std::array<std::array<double, 4>, 3> freq{}, phase{};
  explicit Tremor(Rng& rng) {
    for (auto& axis : freq) {
      for (double& f : axis) f = rng.U(8.0, 12.0);
    }
    for (auto& axis : phase) {
      for (double& p : axis) p = rng.U(0, 2 * kPi);
    }
  }
  Vector3d At(double t) const {
    const double amplitude = kTremor * std::sqrt(2.0 / 4.0);
    Vector3d v = Vector3d::Zero();
    for (int a = 0; a < 3; ++a) {
      for (int k = 0; k < 4; ++k)
        v[a] += amplitude * std::sin(2 * kPi * freq[a][k] * t + phase[a][k]);
    }
    return v;
  }
};

Matrix3d SmallRotation(Rng& rng) {
  return Eigen::AngleAxisd(rng.N(kAngleNoise), rng.RandomUnit()).toRotationMatrix();
}

TrackEntity Entity(const std::string& id, const std::string& cls, const core::SE3& pose,
                   const Vector3d& size) {
  return {id, cls, pose, size};
}

struct Layout {
  Script script;
  DemoTruth truth;
  std::vector<TrackEntity> entities;
  std::string object_id, object_class;
  RotationObserved rotation = RotationObserved::kAxis;
  double end = 0;  // [s] last sample time
  // Position after the release (falling, resting), given the release position; default: stays.
  std::function<Vector3d(double t, const Vector3d& p_release)> after_release =
      [](double, const Vector3d& p) { return p; };
  double track_end_after_release = 0.6;
  std::optional<Vector3d> contact_normal;  // wiping: tremor stays in the board plane in contact
  std::pair<double, double> contact_window{0, 0};  // [s] the face is on the board
};

// Lift and transfer shared by all tasks: returns the transfer start and duration.
struct LiftTransfer {
  double t_transfer, T_transfer;
};
LiftTransfer AddLiftAndTransfer(Rng& rng, Layout& L, double H, const Vector3d& transfer_end) {
  Script& s = L.script;
  const double t_attach = rng.U(0.5, 1.0);
  const double T_lift = 0.7 * rng.Speed();
  s.moves.push_back({t_attach, T_lift, Vector3d(0, 0, H)});
  const Vector3d lifted = s.p0 + Vector3d(0, 0, H);
  const Vector3d D = transfer_end - lifted;
  const double dist = D.head<2>().norm();
  const double t2 = t_attach + T_lift * rng.U(0.45, 0.65);
  const double T2 = (1.3 + 0.6 * dist) * rng.Speed();
  s.moves.push_back({t2, T2, D});
  // A detour sideways (and up) and back, over by 60 % of the transfer.
  const Vector3d side = dist > 1e-6 ? Vector3d(-D.y(), D.x(), 0).normalized() : Vector3d::UnitY();
  const Vector3d bump =
      side * rng.U(0.08, 0.18) * (rng.U(0, 1) < 0.5 ? -1 : 1) + Vector3d(0, 0, rng.U(0.0, 0.08));
  s.moves.push_back({t2 + 0.1 * T2, 0.3 * T2, bump});
  s.moves.push_back({t2 + 0.3 * T2, 0.3 * T2, -bump});
  L.truth.attach =
      FirstTime([&](double t) { return (s.Position(t) - s.p0).norm() >= kMovedDistance; }, t_attach,
                t_attach + 10);
  const double z_rest = s.p0.z();
  L.truth.lift_end =
      FirstTime([&](double t) { return s.Position(t).z() >= z_rest + L.truth.clearance; }, t_attach,
                t_attach + 10);
  return {t2, T2};
}

Layout ContainerTask(Rng& rng, bool bin) {
  Layout L;
  Script& s = L.script;
  L.truth.clearance = TaskClearance(bin ? "can_disposal" : "tape_placement");
  L.object_id = bin ? "can_0" : "tape_0";
  L.object_class = bin ? "can" : "tape";
  const double half_height = bin ? 0.061 : 0.025;
  const core::SE3 table_pose = core::SE3::Translation({bin ? 0.0 : 0.3, 0, 0.375});
  const Vector3d table_size(bin ? 0.8 : 1.2, bin ? 0.6 : 0.7, 0.75);
  L.entities.push_back(Entity("table_0", "table", table_pose, table_size));
  s.p0 =
      Vector3d(bin ? rng.U(-0.2, 0.2) : rng.U(-0.15, 0.05), rng.U(-0.15, 0.15), 0.75 + half_height);
  const double phi = rng.U(-1.0, 1.0);
  Vector3d centre;
  Vector3d size;
  double rim;
  if (bin) {
    const double d = rng.U(0.8, 1.1);
    size = Vector3d(0.3, 0.3, 0.4);
    centre = Vector3d(s.p0.x() + d * std::cos(phi), s.p0.y() + d * std::sin(phi), 0.2);
    rim = 0.4;
    L.entities.push_back(Entity("bin_0", "bin", core::SE3::Translation(centre), size));
  } else {
    const double d = rng.U(0.4, 0.7);
    size = Vector3d(0.3, 0.22, 0.12);
    centre = Vector3d(s.p0.x() + d * std::cos(0.6 * phi), s.p0.y() + d * std::sin(0.6 * phi),
                      0.75 + 0.06);
    rim = 0.87;
    L.entities.push_back(Entity("basket_0", "basket", core::SE3::Translation(centre), size));
  }
  const Vector3d hold(centre.x() + rng.U(-0.03, 0.03), centre.y() + rng.U(-0.02, 0.02),
                      rim + half_height + (bin ? rng.U(0.06, 0.12) : rng.U(0.03, 0.06)));
  const double drop = bin ? rng.U(0.12, 0.25) : rng.U(0.06, 0.12);
  const double H = rng.U(0.12, 0.2);
  const Vector3d above(hold.x() + rng.U(-0.02, 0.02), hold.y() + rng.U(-0.02, 0.02),
                       std::max(hold.z() + drop, s.p0.z() + L.truth.clearance + 0.02));
  const auto [t2, T2] = AddLiftAndTransfer(rng, L, H, above);
  const double t_lower = t2 + T2 * rng.U(0.78, 0.95);
  s.moves.push_back({t_lower, 0.6 * rng.Speed(), hold - above});
  const double r_interaction = 0.5 * std::min(size.x(), size.y());
  L.truth.interaction_start = FirstTime(
      [&](double t) { return (s.Position(t) - centre).head<2>().norm() <= r_interaction; },
      L.truth.lift_end, s.End());
  const double end_of_motion = s.End();
  L.truth.stop = SettledAt(s, end_of_motion);
  L.truth.release = end_of_motion + rng.U(0.3, 0.6);
  const double floor_z = bin ? 0.02 + half_height : 0.76 + half_height;
  L.after_release = [floor_z](double dt, const Vector3d& p) {
    return Vector3d(p.x(), p.y(), std::max(floor_z, p.z() - 0.5 * kGravity * dt * dt));
  };
  // The can falls out of sight inside the bin; the tape stays visible in the shallow basket.
  L.track_end_after_release = bin ? 0.15 : 0.6;
  L.rotation = RotationObserved::kAxis;
  return L;
}

Layout Wiping(Rng& rng) {
  Layout L;
  Script& s = L.script;
  L.truth.clearance = TaskClearance("wiping");
  L.object_id = "eraser_0";
  L.object_class = "eraser";
  L.rotation = RotationObserved::kFull;
  L.entities.push_back(
      Entity("table_0", "table", core::SE3::Translation({0, 0, 0.375}), {0.8, 0.6, 0.75}));
  s.p0 = Vector3d(rng.U(-0.1, 0.1), rng.U(-0.1, 0.1), 0.75 + 0.02);
  s.R0 = Eigen::AngleAxisd(rng.U(-kPi, kPi), Vector3d::UnitZ()).toRotationMatrix();
  // The board on a wall facing −x: its z axis (normal) points into the room.
  const double x_wall = s.p0.x() + rng.U(0.6, 0.9);
  Matrix3d R_board;
  R_board << Vector3d(0, -1, 0), Vector3d(0, 0, 1), Vector3d(-1, 0, 0);
  const Vector3d board_centre(x_wall, rng.U(-0.3, 0.3), rng.U(1.15, 1.35));
  const core::SE3 board(core::SO3::FromMatrix(R_board), board_centre);
  L.entities.push_back(Entity("board_0", "board", board, {1.0, 0.7, 0.02}));
  const Vector3d n = R_board.col(2), u = R_board.col(0), v = R_board.col(1);
  const Vector3d surface = board * Vector3d(0, 0, 0.01);
  constexpr double kHalfThickness = 0.02;  // the felt face is 2 cm below the eraser's centre
  // Eraser orientation on the board: z along the board normal, long side along the board's x.
  Matrix3d R_contact;
  R_contact << u, n.cross(u), n;
  const double width = rng.U(0.2, 0.3);
  const int strokes = static_cast<int>(rng.U(3, 6));
  const Vector3d region_start =
      surface + u * (rng.U(-0.2, 0.2) - 0.5 * width) + v * rng.U(0.0, 0.15) + n * kHalfThickness;
  const double pre = rng.U(0.16, 0.22);
  const double H = rng.U(0.1, 0.18);
  const auto [t2, T2] = AddLiftAndTransfer(rng, L, H, region_start + n * pre);
  // Turn from the table pose to the board pose during the transfer, done before the engagement
  // starts, so the felt face arrives flat on the board.
  const double t_engage = t2 + T2 * rng.U(0.85, 0.97);
  const Eigen::AngleAxisd turn(R_contact * s.R0.transpose());
  s.turns.push_back({t2, std::min(0.9 * T2, t_engage - t2), turn.axis(), turn.angle()});
  const double T_engage = 0.5 * rng.Speed();
  s.moves.push_back({t_engage, T_engage, -n * pre});
  double t = t_engage + T_engage;  // on the board
  double direction = 1;
  for (int k = 0; k < strokes; ++k) {
    const double T = rng.U(0.35, 0.55) * rng.Speed();
    Vector3d D = u * width * direction;
    if (k + 1 < strokes) D -= v * 0.05;
    s.moves.push_back({t, T, D});
    t += 0.85 * T;
    direction = -direction;
  }
  const double strokes_end = s.End();
  s.moves.push_back({strokes_end, 0.5 * rng.Speed(), n * rng.U(0.1, 0.15)});
  L.contact_normal = n;
  const auto face_gap = [&, n, surface](double time) {
    const Vector3d face = s.Position(time) - s.Rotation(time).col(2) * kHalfThickness;
    return n.dot(face - surface);
  };
  L.truth.interaction_start =
      FirstTime([&](double time) { return face_gap(time) <= kBoardApproachDistance; },
                L.truth.lift_end, s.End());
  L.truth.contact_begin = FirstTime([&](double time) { return face_gap(time) <= kContactDistance; },
                                    L.truth.interaction_start, s.End());
  L.truth.contact_end = FirstTime([&](double time) { return face_gap(time) > kContactDistance; },
                                  strokes_end, s.End() + 1);
  L.contact_window = {*L.truth.contact_begin, *L.truth.contact_end};  // pressed on the board
  L.truth.stop = SettledAt(s, s.End());
  L.truth.release.reset();  // the eraser stays in hand
  return L;
}

Layout Pouring(Rng& rng) {
  Layout L;
  Script& s = L.script;
  L.truth.clearance = TaskClearance("pouring");
  L.object_id = "cup_0";
  L.object_class = "cup";
  L.rotation = RotationObserved::kAxis;
  L.entities.push_back(
      Entity("table_0", "table", core::SE3::Translation({0.3, 0, 0.375}), {1.2, 0.7, 0.75}));
  constexpr double kHalf = 0.05, kRadius = 0.04;
  s.p0 = Vector3d(rng.U(-0.15, 0.05), rng.U(-0.15, 0.15), 0.75 + kHalf);
  const double phi = rng.U(-0.6, 0.6);
  const double d = rng.U(0.35, 0.55);
  const Vector3d tray(s.p0.x() + d * std::cos(phi), s.p0.y() + d * std::sin(phi), 0.75 + 0.02);
  L.entities.push_back(Entity("tray_0", "tray", core::SE3::Translation(tray), {0.3, 0.2, 0.04}));
  const Vector3d to_tray = Vector3d(tray.x() - s.p0.x(), tray.y() - s.p0.y(), 0).normalized();
  // Pour with the lip over the tray's near half, 12–20 cm above it.
  s.lip_offset = -(to_tray * kRadius + Vector3d(0, 0, kHalf));  // from the lip to the centre
  s.turns_about_lip = true;
  const Vector3d lip_at_pour = tray - to_tray * rng.U(0.0, 0.05) + Vector3d(0, 0, rng.U(0.12, 0.2));
  const Vector3d centre_at_pour = lip_at_pour + s.lip_offset;
  const double H = rng.U(0.12, 0.2);
  const auto [t2, T2] = AddLiftAndTransfer(rng, L, H, centre_at_pour);
  const double t_tilt = t2 + T2 - rng.U(0.0, 0.1);
  const double T_tilt = rng.U(0.7, 1.1) * rng.Speed();
  const double angle = rng.U(100, 130) * kPi / 180;
  const Vector3d axis = Vector3d::UnitZ().cross(to_tray).normalized();  // tips the top toward it
  s.turns.push_back({t_tilt, T_tilt, axis, angle});
  const double t_return = t_tilt + T_tilt + rng.U(0.4, 0.8);
  const double T_return = rng.U(0.7, 1.1) * rng.Speed();
  s.turns.push_back({t_return, T_return, axis, -angle});
  const auto tilt = [&](double time) {
    return std::acos(std::clamp((s.Rotation(time) * Vector3d::UnitZ()).z(), -1.0, 1.0));
  };
  L.truth.interaction_start =
      FirstTime([&](double time) { return tilt(time) > kTiltedAngle; }, t_tilt, t_tilt + 5);
  const double upright_exact = t_return + T_return;
  L.truth.upright =
      HoldsFrom([&](double time) { return tilt(time) <= kTiltedAngle; }, t_return, upright_exact);
  // Place it down beside the tray.
  const Vector3d place(tray.x() - to_tray.x() * rng.U(0.22, 0.3),
                       tray.y() - to_tray.y() * rng.U(0.22, 0.3) + rng.U(-0.05, 0.05),
                       0.75 + kHalf);
  s.moves.push_back(
      {upright_exact + rng.U(0.0, 0.1), rng.U(0.8, 1.2) * rng.Speed(), place - centre_at_pour});
  L.truth.stop = SettledAt(s, s.End());
  L.truth.release = s.End() + rng.U(0.3, 0.5);
  return L;
}

}  // namespace

double TaskClearance(const std::string& task) {
  if (task == "wiping") return 0.06;
  if (task == "can_disposal" || task == "tape_placement" || task == "pouring") return 0.08;
  throw Error("unknown task \"" + task +
              "\" (known: can_disposal, tape_placement, wiping, pouring)");
}

double TaskClearanceOr(const std::string& task, double fallback) {
  for (const std::string& known : DemoTasks()) {
    if (known == task) return TaskClearance(task);
  }
  return fallback;
}

std::vector<std::string> DemoTasks() {
  return {"can_disposal", "tape_placement", "wiping", "pouring"};
}

namespace {

// A generated demonstration before sampling: the layout, the hand's tremor and the generator's
// random state (which the noisy track goes on drawing from).
struct Generated {
  std::shared_ptr<const Layout> layout;
  std::shared_ptr<const Tremor> tremor;
  Rng rng{0};
  double held_until = 0, end = 0;
  Vector3d p_release = Vector3d::Zero();

  // The true pose at `t`: the script, the tremor while held, the fall after the release.
  void TruePose(double t, Vector3d* p, Matrix3d* R) const {
    const Layout& L = *layout;
    const Script& s = L.script;
    if (L.truth.release && t > *L.truth.release) {
      *p = L.after_release(t - *L.truth.release, p_release);
      *R = s.Rotation(*L.truth.release);
      return;
    }
    *p = s.Position(t);
    *R = s.Rotation(t);
    // Tremor ramps in over 0.15 s once the object moves and stops with the hand.
    const double envelope =
        std::clamp((t - L.truth.attach) / 0.15, 0.0, 1.0) * (t <= held_until ? 1.0 : 0.0);
    Vector3d shake = tremor->At(t) * envelope;
    if (L.contact_normal && t >= L.contact_window.first && t <= L.contact_window.second) {
      shake -= L.contact_normal->dot(shake) * *L.contact_normal;  // pressed on the board
    }
    *p += shake;
  }
};

Generated Generate(const std::string& task, std::uint64_t seed) {
  TaskClearance(task);  // validates the name
  Generated g;
  g.rng = Rng(seed * 7919 + std::hash<std::string>{}(task) % 100003);
  Rng& rng = g.rng;
  auto layout = std::make_shared<Layout>(task == "can_disposal"     ? ContainerTask(rng, true)
                                         : task == "tape_placement" ? ContainerTask(rng, false)
                                         : task == "wiping"         ? Wiping(rng)
                                                                    : Pouring(rng));
  Layout& L = *layout;
  const Script& s = L.script;
  g.held_until = L.truth.release ? *L.truth.release : s.End() + 0.6;
  g.end = L.truth.release ? *L.truth.release + L.track_end_after_release : s.End() + 0.6;
  // One occluded stretch of 0.3–0.8 s inside the transfer, 0.15 s clear of its ends where the
  // transfer is long enough, and centred in it where it is not.
  const double lo = L.truth.lift_end + 0.15, hi = L.truth.interaction_start - 0.15;
  const double length = std::max(0.3, std::min(rng.U(0.3, 0.8), hi - lo));
  const double start = hi - lo >= length
                           ? rng.U(lo, hi - length)
                           : 0.5 * (L.truth.lift_end + L.truth.interaction_start) - 0.5 * length;
  L.truth.occluded.push_back({start, start + length});
  g.tremor = std::make_shared<Tremor>(rng);
  g.p_release = s.Position(g.held_until);
  g.layout = std::move(layout);
  return g;
}

}  // namespace

Demo GenerateDemo(const std::string& task, std::uint64_t seed) {
  Generated g = Generate(task, seed);
  Rng& rng = g.rng;
  const Layout& L = *g.layout;
  const double end = g.end;
  ObjectTrack track;
  track.format = perception::kTrackFormat;
  track.object_id = L.object_id;
  track.object_class = L.object_class;
  track.object_axis = Vector3d::UnitZ();
  track.source = "saki demo-track --task " + task + " --seed " + std::to_string(seed);
  track.entities = L.entities;
  for (int k = 0; k / kRate <= end + 1e-9; ++k) {
    const double t = k / kRate;
    TrackFrame f;
    f.t = t;
    Vector3d p;
    Matrix3d R;
    g.TruePose(t, &p, &R);
    const bool occluded = std::any_of(L.truth.occluded.begin(), L.truth.occluded.end(),
                                      [&](const auto& o) { return t >= o.first && t <= o.second; });
    if (occluded) {
      f.measured = false;
      f.position = p;  // replaced by the bridge below
      f.rotation = RotationObserved::kNone;
    } else {
      f.position = p + Vector3d(rng.N(kNoise), rng.N(kNoise), rng.N(kNoise));
      const Matrix3d R_seen = SmallRotation(rng) * R;
      f.rotation = L.rotation;
      f.axis = (R_seen * track.object_axis).normalized();
      if (L.rotation == RotationObserved::kFull) {
        Eigen::Quaterniond q(R_seen);
        q.normalize();
        if (q.w() < 0) q.coeffs() = -q.coeffs();
        f.orientation = q;
        f.axis = q * track.object_axis;  // exactly consistent with the orientation
      }
    }
    track.frames.push_back(f);
  }
  // Bridge occluded stretches linearly between the measured frames around them.
  for (std::size_t k = 0; k < track.frames.size(); ++k) {
    if (track.frames[k].measured) continue;
    std::size_t a = k, b = k;
    while (a > 0 && !track.frames[a].measured) --a;
    while (b + 1 < track.frames.size() && !track.frames[b].measured) ++b;
    for (std::size_t j = a + 1; j < b; ++j) {
      const double w =
          (track.frames[j].t - track.frames[a].t) / (track.frames[b].t - track.frames[a].t);
      track.frames[j].position = (1 - w) * track.frames[a].position + w * track.frames[b].position;
    }
    k = b;
  }
  return {std::move(track), L.truth};
}

DemoMotion GenerateDemoMotion(const std::string& task, std::uint64_t seed) {
  auto g = std::make_shared<const Generated>(Generate(task, seed));
  const Layout& L = *g->layout;
  DemoMotion m;
  m.task = task;
  m.object_id = L.object_id;
  m.object_class = L.object_class;
  m.rotation = L.rotation;
  m.entities = L.entities;
  m.truth = L.truth;
  m.truth.occluded.clear();  // a recording's occlusions come from rendering, not from a script
  m.end = g->end;
  m.held_until = g->held_until;
  m.pose = [g](double t) {
    Vector3d p;
    Matrix3d R;
    g->TruePose(t, &p, &R);
    return core::SE3(core::SO3::FromMatrix(R), p);
  };
  return m;
}

}  // namespace saki::skill

#include "sim/task_world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "core/assets.h"
#include "core/error.h"
#include "sim/mjcf.h"

namespace saki::sim {
namespace {

class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : rng_(seed) {}
  double Uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng_); }

 private:
  std::mt19937_64 rng_;
};

scene::Geometry Box(double x, double y, double z) {
  scene::Geometry g;
  g.shape = scene::Shape::kBox;
  g.size = Eigen::Vector3d(x, y, z);
  return g;
}

scene::Geometry Cylinder(double radius, double height) {
  scene::Geometry g;
  g.shape = scene::Shape::kCylinder;
  g.size = Eigen::Vector2d(radius, height);
  return g;
}

core::SE3 Placed(double x, double y, double z, double yaw) {
  return core::SE3(core::SO3::RotZ(yaw), Eigen::Vector3d(x, y, z));
}

// Distance from a point to an axis-aligned rectangle of half sizes `half` in a frame at `X`.
double DistanceToFootprint(const core::SE3& X, const Eigen::Vector2d& half,
                           const Eigen::Vector2d& p) {
  const Eigen::Vector3d local = X.Inverse() * Eigen::Vector3d(p.x(), p.y(), X.translation().z());
  const Eigen::Vector2d outside(std::max(0.0, std::abs(local.x()) - half.x()),
                                std::max(0.0, std::abs(local.y()) - half.y()));
  return outside.norm();
}

// A 0.75 m high table of length × width at `distance` from the origin in the direction
// `bearing`, turned by `yaw`.
TaskObject Table(double length, double width, double distance, double bearing, double yaw) {
  return TaskObject{"table",
                    "table",
                    Box(length, width, 0.75),
                    Placed(distance * std::cos(bearing), distance * std::sin(bearing), 0.375, yaw),
                    false,
                    0.0,
                    Eigen::Vector3d(0.45, 0.32, 0.2)};
}

TaskLayout MakeS4(std::uint64_t seed) {
  Sampler rng(seed);
  TaskLayout L;
  L.task = "s4";
  L.seed = seed;
  const double table_distance = rng.Uniform(1.3, 2.0), table_bearing = rng.Uniform(-0.7, 0.7);
  const double table_yaw = rng.Uniform(-0.4, 0.4);
  const TaskObject table = Table(0.8, 0.6, table_distance, table_bearing, table_yaw);
  // The can on the table half that faces the robot, 0.12 m or more inside the edges.
  const Eigen::Vector3d to_robot_local =
      table.pose.rotation().Inverse() * (-table.pose.translation());
  Eigen::Vector2d can_local;
  for (int tries = 0;; ++tries) {
    can_local = {rng.Uniform(-0.28, 0.28), rng.Uniform(-0.18, 0.18)};
    if (can_local.dot(to_robot_local.head<2>()) >= 0) break;
    SAKI_THROW_UNLESS(tries < 1000, "s4 layout: no can placement found");
  }
  const Eigen::Vector3d can_world =
      table.pose * Eigen::Vector3d(can_local.x(), can_local.y(), 0.375 + 0.061);
  TaskObject can{"can",
                 "can",
                 Cylinder(0.033, 0.122),
                 Placed(can_world.x(), can_world.y(), can_world.z(),
                        rng.Uniform(-std::numbers::pi, std::numbers::pi)),
                 true,
                 0.35,
                 Eigen::Vector3d(0.85, 0.1, 0.1)};
  // The bin: clear of the table and of the robot's start.
  TaskObject bin{
      "bin", "bin", Box(0.3, 0.3, 0.4), {}, false, 0.0, Eigen::Vector3d(0.2, 0.45, 0.25)};
  scene::Opening opening;
  opening.X_EO = core::SE3::Translation(Eigen::Vector3d(0, 0, 0.2));
  opening.size = Eigen::Vector2d(0.28, 0.28);
  bin.geometry.opening = opening;
  const double bin_radius = std::hypot(0.15, 0.15);
  for (int tries = 0;; ++tries) {
    const double r = rng.Uniform(1.2, 2.2),
                 bearing = rng.Uniform(-std::numbers::pi, std::numbers::pi);
    const Eigen::Vector2d p = table.pose.translation().head<2>() +
                              r * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const double yaw = rng.Uniform(-std::numbers::pi / 4, std::numbers::pi / 4);
    if (DistanceToFootprint(table.pose, Eigen::Vector2d(0.4, 0.3), p) - bin_radius >= 0.4 &&
        p.norm() - bin_radius >= 0.9) {
      bin.pose = Placed(p.x(), p.y(), 0.2, yaw);
      break;
    }
    SAKI_THROW_UNLESS(tries < 1000, "s4 layout: no bin placement found");
  }
  L.objects = {table, can, bin};
  L.robot_start = Eigen::Vector3d(0, 0, rng.Uniform(-std::numbers::pi, std::numbers::pi));
  return L;
}

scene::Geometry OpenBox(double x, double y, double z) {
  scene::Geometry g = Box(x, y, z);
  scene::Opening opening;
  opening.X_EO = core::SE3::Translation(Eigen::Vector3d(0, 0, z / 2));
  opening.size = Eigen::Vector2d(x - 0.02, y - 0.02);
  g.opening = opening;
  return g;
}

// A roll of tape and an open basket on `table`, both in the half facing `toward` (a world
// point), within 0.3 m of that edge and 0.12 m or more inside the others, 0.25–0.5 m apart.
void TapeAndBasketOn(const TaskObject& table, const Eigen::Vector2d& toward, Sampler& rng,
                     TaskObject* tape, TaskObject* basket) {
  const Eigen::Vector3d to =
      table.pose.rotation().Inverse() *
      (Eigen::Vector3d(toward.x(), toward.y(), 0.375) - table.pose.translation());
  const Eigen::Vector2d half = table.geometry.size.head<2>() / 2;
  const int axis = std::abs(to.x()) / half.x() > std::abs(to.y()) / half.y() ? 0 : 1;
  const double sign = to[axis] > 0 ? 1.0 : -1.0;
  auto on_table = [&](double margin_near, double margin_side) {
    Eigen::Vector2d p;
    p[axis] = sign * (half[axis] - rng.Uniform(margin_near, 0.3));
    const int other = 1 - axis;
    p[other] = rng.Uniform(-(half[other] - margin_side), half[other] - margin_side);
    return p;
  };
  const double yaw =
      std::atan2(table.pose.rotation().matrix()(1, 0), table.pose.rotation().matrix()(0, 0));
  *tape = TaskObject{"tape", "tape", Cylinder(0.05, 0.05),           {},
                     true,   0.1,    Eigen::Vector3d(0.9, 0.75, 0.2)};
  tape->ring_inner_radius = 0.035;
  *basket = TaskObject{"basket", "basket", OpenBox(0.3, 0.22, 0.12),       {},
                       false,    0.0,      Eigen::Vector3d(0.3, 0.35, 0.7)};
  for (int tries = 0;; ++tries) {
    const Eigen::Vector2d t = on_table(0.12, 0.12), b = on_table(0.17, 0.2);
    const double apart = (t - b).norm();
    if (apart >= 0.25 && apart <= 0.5) {
      const Eigen::Vector3d tw = table.pose * Eigen::Vector3d(t.x(), t.y(), 0.375 + 0.025);
      const Eigen::Vector3d bw = table.pose * Eigen::Vector3d(b.x(), b.y(), 0.375 + 0.06);
      tape->pose = Placed(tw.x(), tw.y(), tw.z(), rng.Uniform(-std::numbers::pi, std::numbers::pi));
      basket->pose = Placed(bw.x(), bw.y(), bw.z(), yaw + rng.Uniform(-0.3, 0.3));
      return;
    }
    SAKI_THROW_UNLESS(tries < 1000, "layout: no tape and basket placement found");
  }
}

TaskLayout MakeTapeLocal(std::uint64_t seed) {
  Sampler rng(seed);
  TaskLayout L;
  L.task = "tape_local";
  L.seed = seed;
  const double distance = rng.Uniform(1.4, 1.65), bearing = rng.Uniform(-0.3, 0.3);
  const double table_yaw = bearing + rng.Uniform(-0.3, 0.3);
  const TaskObject table = Table(1.2, 0.7, distance, bearing, table_yaw);
  TaskObject tape, basket;
  TapeAndBasketOn(table, Eigen::Vector2d::Zero(), rng, &tape, &basket);
  L.objects = {table, tape, basket};
  L.robot_start = Eigen::Vector3d(0, 0, bearing + rng.Uniform(-0.5, 0.5));
  return L;
}

TaskLayout MakeS5(std::uint64_t seed) {
  Sampler rng(seed);
  TaskLayout L;
  L.task = "s5";
  L.seed = seed;
  const double distance = rng.Uniform(1.3, 1.9), bearing = rng.Uniform(-0.6, 0.6);
  const double table_yaw = bearing + rng.Uniform(-0.4, 0.4);
  const TaskObject table = Table(1.2, 0.7, distance, bearing, table_yaw);
  const Eigen::Vector3d to_robot = table.pose.rotation().Inverse() * (-table.pose.translation());
  TaskObject cup{
      "cup", "cup", Cylinder(0.04, 0.1), {}, true, 0.15, Eigen::Vector3d(0.95, 0.95, 0.9)};
  cup.ring_inner_radius = 0.035;
  cup.bottom = true;
  TaskObject tray{"tray", "tray", OpenBox(0.3, 0.2, 0.04),        {},
                  false,  0.0,    Eigen::Vector3d(0.25, 0.3, 0.6)};
  for (int tries = 0;; ++tries) {
    SAKI_THROW_UNLESS(tries < 2000, "s5 layout: no cup and tray placement found");
    const Eigen::Vector2d c(rng.Uniform(-0.48, 0.48), rng.Uniform(-0.23, 0.23));
    const Eigen::Vector2d t(rng.Uniform(-0.43, 0.43), rng.Uniform(-0.23, 0.23));
    if (c.dot(to_robot.head<2>()) < 0 || t.dot(to_robot.head<2>()) < -0.05) continue;
    const double apart = (c - t).norm();
    if (apart < 0.25 || apart > 0.45) continue;
    const Eigen::Vector3d cw = table.pose * Eigen::Vector3d(c.x(), c.y(), 0.375 + 0.05);
    const Eigen::Vector3d tw = table.pose * Eigen::Vector3d(t.x(), t.y(), 0.375 + 0.02);
    cup.pose = Placed(cw.x(), cw.y(), cw.z(), rng.Uniform(-std::numbers::pi, std::numbers::pi));
    tray.pose = Placed(tw.x(), tw.y(), tw.z(), rng.Uniform(-std::numbers::pi, std::numbers::pi));
    break;
  }
  L.objects = {table, cup, tray};
  for (int b = 0; b < 3; ++b) {  // the balls, side by side on the cup's bottom
    scene::Geometry g;
    g.shape = scene::Shape::kSphere;
    g.size = Eigen::VectorXd::Constant(1, 0.012);
    const double a =
        2 * std::numbers::pi * b / 3;  // 14.5 mm from the axis: 1 mm between neighbours
    const Eigen::Vector3d p =
        cup.pose.translation() +
        Eigen::Vector3d(0.0145 * std::cos(a), 0.0145 * std::sin(a), -0.05 + 0.005 + 0.012 + 0.0005);
    TaskObject ball{"ball" + std::to_string(b),     "ball", g,
                    Placed(p.x(), p.y(), p.z(), 0), true,   0.01,
                    Eigen::Vector3d(0.9, 0.2, 0.6)};
    ball.observable = false;
    // Hard plastic balls: sliding friction 0.4, little rolling resistance (a rolling length of
    // 0.05 mm), and their own parameters in every contact (with rubber-like friction between
    // neighbours, balls lying side by side lock each other's rolling and only slide out past
    // 135° of tilt).
    ball.friction = Eigen::Vector3d(0.4, 0.002, 5e-5);
    ball.contact_priority = 1;
    L.objects.push_back(ball);
  }
  L.robot_start = Eigen::Vector3d(0, 0, rng.Uniform(-std::numbers::pi, std::numbers::pi));
  return L;
}

// L1's first two stages in one world: S4's table, can and floor bin, and a second table with the
// tape and basket 1.6–2.4 m from the bin, its near edge facing the bin, clear of everything else
// by 0.9 m (room to drive), within 3.6 m of the robot's start (seen by the first scan).
TaskLayout MakeL1ab(std::uint64_t seed) {
  TaskLayout L = MakeS4(seed);
  L.task = "l1_ab";
  Sampler rng(seed ^ 0x9e3779b97f4a7c15ull);
  const TaskObject& table1 = L.object("table");
  const Eigen::Vector2d bin = L.object("bin").pose.translation().head<2>();
  const Eigen::Vector2d half(0.5, 0.3);
  for (int tries = 0;; ++tries) {
    SAKI_THROW_UNLESS(tries < 5000, "l1_ab layout: no place for the second table");
    const double r = rng.Uniform(1.6, 2.4),
                 bearing = rng.Uniform(-std::numbers::pi, std::numbers::pi);
    const Eigen::Vector2d c = bin + r * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    const double yaw = rng.Uniform(-std::numbers::pi, std::numbers::pi);
    const core::SE3 pose = Placed(c.x(), c.y(), 0.375, yaw);
    const double table_radius = half.norm();
    if (c.norm() > 3.6 || c.norm() - table_radius < 1.0) continue;
    if (DistanceToFootprint(pose, half, bin) < 0.9 + 0.22) continue;
    if ((c - table1.pose.translation().head<2>()).norm() < table_radius + 0.5 + 0.9) continue;
    TaskObject table2{"table2", "table", Box(1.0, 0.6, 0.75),           pose,
                      false,    0.0,     Eigen::Vector3d(0.5, 0.4, 0.3)};
    TaskObject tape, basket;
    TapeAndBasketOn(table2, bin, rng, &tape, &basket);
    L.objects.push_back(table2);
    L.objects.push_back(tape);
    L.objects.push_back(basket);
    return L;
  }
}

}  // namespace

const TaskObject& TaskLayout::object(std::string_view body) const {
  for (const TaskObject& o : objects) {
    if (o.body == body) return o;
  }
  throw Error("task layout " + task + ": no object \"" + std::string(body) + "\"");
}

std::vector<std::string> TaskNames() { return {"s4", "s5", "tape_local", "l1_ab"}; }

TaskLayout MakeLayout(std::string_view task, std::uint64_t seed) {
  if (task == "s4") return MakeS4(seed);
  if (task == "tape_local") return MakeTapeLocal(seed);
  if (task == "s5") return MakeS5(seed);
  if (task == "l1_ab") return MakeL1ab(seed);
  std::string known;
  for (const std::string& n : TaskNames()) known += (known.empty() ? "" : ", ") + n;
  throw Error("unknown task world \"" + std::string(task) + "\" (known: " + known + ")");
}

std::filesystem::path WriteTaskWorld(const TaskLayout& layout, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  const std::filesystem::path robot = core::AssetPath("robots/ranger_nero.xml");
  std::filesystem::copy_file(robot, dir / "robot.xml",
                             std::filesystem::copy_options::overwrite_existing);
  std::ostringstream out;
  out << "<!-- Task world " << layout.task << ", seed " << layout.seed
      << ": written by saki (sim::WriteTaskWorld); regenerate with the same task and seed. -->\n"
      << "<mujoco model=\"saki_" << layout.task << "_" << layout.seed << "\">\n"
      << "  <include file=\"robot.xml\"/>\n  <asset>\n"
      << "    <texture name=\"floor_tex\" type=\"2d\" builtin=\"checker\" rgb1=\"0.55 0.55 0.52\" "
         "rgb2=\"0.35 0.35 0.33\" width=\"512\" height=\"512\" mark=\"random\" random=\"0.05\" "
         "markrgb=\"0.8 0.8 0.8\"/>\n"
      << "    <material name=\"floor_mat\" texture=\"floor_tex\" texrepeat=\"8 8\"/>\n";
  for (const TaskObject& o : layout.objects) WriteObjectMaterial(out, o);
  out << "  </asset>\n  <worldbody>\n"
      << "    <light name=\"sun\" pos=\"2 -2 4\" dir=\"-0.4 0.4 -1\" directional=\"true\" "
         "diffuse=\"0.7 0.7 0.7\"/>\n"
      << "    <light name=\"fill\" pos=\"-2 2 3\" dir=\"0.4 -0.4 -1\" directional=\"true\" "
         "diffuse=\"0.3 0.3 0.3\" castshadow=\"false\"/>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\" material=\"floor_mat\"/>\n";
  for (const TaskObject& o : layout.objects) WriteObject(out, o);
  // An overview camera looking down at the middle of the layout from the robot's side.
  Eigen::Vector3d centre(layout.robot_start.x(), layout.robot_start.y(), 0.4);
  for (const TaskObject& o : layout.objects) centre += o.pose.translation();
  centre /= static_cast<double>(layout.objects.size() + 1);
  Eigen::Vector2d back =
      Eigen::Vector2d(layout.robot_start.x(), layout.robot_start.y()) - centre.head<2>();
  if (back.norm() < 1e-6) back = Eigen::Vector2d(-1, 0);
  back.normalize();
  const Eigen::Vector3d eye = centre + Eigen::Vector3d(3.2 * back.x(), 3.2 * back.y(), 3.0);
  const Eigen::Vector3d forward = (centre - eye).normalized();
  const Eigen::Vector3d right = forward.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d up = right.cross(forward);
  out << "    <camera name=\"overview\" pos=\"" << Vec(eye) << "\" xyaxes=\"" << Vec(right) << " "
      << Vec(up) << "\" fovy=\"60\"/>\n  </worldbody>\n</mujoco>\n";
  const std::filesystem::path file = dir / "world.xml";
  std::ofstream f(file);
  f << out.str();
  SAKI_THROW_UNLESS(f.good(), file.string() + ": could not write the task world");
  return file;
}

World LoadTaskWorld(const TaskLayout& layout, const std::filesystem::path& dir) {
  World world = World::Load((dir / "world.xml").string());
  const robot::Model& model = world.robot();
  world.SetConfiguration(model.HomeConfiguration(
      core::SE2(layout.robot_start.x(), layout.robot_start.y(), layout.robot_start.z())));
  for (int arm = 0; arm < static_cast<int>(model.arms().size()); ++arm) {
    world.SetGripper(arm, model.arms()[arm].max_opening);
  }
  return world;
}

bool Resting(const TaskLayout& layout, const World& world) {
  for (const TaskObject& o : layout.objects) {
    if (!o.free) continue;
    const mjtNum* v = world.data()->cvel + 6 * world.BodyId(o.body);
    if (Eigen::Vector3d(v[3], v[4], v[5]).norm() >= 0.05 ||
        Eigen::Vector3d(v[0], v[1], v[2]).norm() >= 0.5) {
      return false;
    }
  }
  return true;
}

namespace {

// One "object inside container" stage: the object's centre inside the container's inner volume
// (walls 1 cm thick).
TaskCheck Inside(const TaskLayout& layout, const World& world, const std::string& object,
                 const std::string& container) {
  const int body = world.BodyId(object);
  const core::SE3 X_WC = world.BodyPose(world.BodyId(container));
  const Eigen::Vector3d p = X_WC.Inverse() * world.BodyPose(body).translation();
  const mjtNum* v = world.data()->cvel + 6 * body;  // [angular, linear] at the centre of mass
  const double speed = Eigen::Vector3d(v[3], v[4], v[5]).norm();
  const Eigen::Vector3d inner =
      layout.object(container).geometry.size / 2 - Eigen::Vector3d(0.01, 0.01, 0.0);
  const bool inside = std::abs(p.x()) < inner.x() && std::abs(p.y()) < inner.y() &&
                      p.z() > -inner.z() && p.z() < inner.z();
  TaskCheck check;
  check.success = inside;
  std::ostringstream s;
  s.precision(3);
  s << object << " at (" << p.x() << ", " << p.y() << ", " << p.z() << ") m in the " << container
    << " frame, " << (inside ? "inside" : "outside") << " the " << container << ", speed " << speed
    << " m/s";
  check.detail = s.str();
  check.stages.emplace_back(object + "_in_" + container, inside);
  return check;
}

}  // namespace

TaskCheck CheckTask(const TaskLayout& layout, const World& world) {
  if (layout.task == "s4") return Inside(layout, world, "can", "bin");
  if (layout.task == "tape_local") return Inside(layout, world, "tape", "basket");
  if (layout.task == "s5") {
    TaskCheck all;
    all.success = true;
    int balls = 0, in_tray = 0;
    std::string outside;
    for (const TaskObject& o : layout.objects) {
      if (o.class_name != "ball") continue;
      const TaskCheck b = Inside(layout, world, o.body, "tray");
      all.success &= b.success;
      ++balls;
      in_tray += b.success;
      if (!b.success) outside += b.detail + "; ";
      all.stages.push_back(b.stages[0]);
    }
    all.detail =
        std::to_string(in_tray) + " of " + std::to_string(balls) + " balls in the tray; " + outside;
    // The cup upright, on the table, let go.
    const int cup = world.BodyId("cup");
    const core::SE3 X = world.BodyPose(cup);
    const double tilt = std::acos(std::clamp(X.rotation().matrix()(2, 2), -1.0, 1.0));
    const double table_top = layout.object("table").pose.translation().z() + 0.375;
    const bool down = std::abs(X.translation().z() - (table_top + 0.05)) < 0.01;
    // Held: pinched between both fingers of a gripper (a finger grazing the standing cup after
    // the release is not holding it).
    const bool held = world.Pinched(cup);
    const bool placed = tilt < 0.3 && down && !held;
    all.success &= placed;
    std::ostringstream s;
    s.precision(3);
    s << "cup tilt " << tilt << " rad, " << (down ? "on the table" : "not on the table") << ", "
      << (held ? "still held" : "released");
    all.detail += s.str();
    all.stages.emplace_back("cup_placed_upright", placed);
    return all;
  }
  if (layout.task == "l1_ab") {
    const TaskCheck a = Inside(layout, world, "can", "bin");
    const TaskCheck b = Inside(layout, world, "tape", "basket");
    TaskCheck both;
    both.success = a.success && b.success;
    both.detail = a.detail + "; " + b.detail;
    both.stages = {a.stages[0], b.stages[0]};
    return both;
  }
  throw Error("CheckTask: no success check for task \"" + layout.task + "\"");
}

}  // namespace saki::sim

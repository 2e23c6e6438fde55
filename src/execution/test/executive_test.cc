#include "execution/executive.h"
#include "execution/log_plot.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/assets.h"
#include "sim/mujoco_backend.h"
#include "sim/simulated_camera.h"
#include "sim/task_world.h"

namespace saki::execution {
namespace {

// A fresh folder under the temporary directory with the s4 world of `seed` written into it.
std::filesystem::path S4Folder(const std::string& name, std::uint64_t seed,
                               sim::TaskLayout* layout) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  *layout = sim::MakeLayout("s4", seed);
  sim::WriteTaskWorld(*layout, dir / "world");
  return dir;
}

// The executive on the bundled S4 goal, skills and object models.
RunResult RunS4(Executive& executive) {
  return executive.Run(assembly::LoadGoal(core::AssetPath("goals/s4.goal.json")),
                       assembly::LoadSkillDirectory(core::AssetPath("skills")),
                       skill::LoadObjectModels(core::AssetPath("objects")));
}

// A backend that forwards everything to another; the test robots below change one part.
class Forwarding : public robot::RobotBackend {
 public:
  explicit Forwarding(robot::RobotBackend& inner) : inner_(inner) {}
  void Send(const robot::TimedPlan& plan, double switch_time) override {
    inner_.Send(plan, switch_time);
  }
  robot::RobotState Report() override { return inner_.Report(); }
  void Advance(double seconds) override { inner_.Advance(seconds); }
  void Stop() override { inner_.Stop(); }
  double now() const override { return inner_.now(); }

 protected:
  robot::RobotBackend& inner_;
};

// A robot whose reports stop arriving after `live_for` seconds (a lost connection): the clock in
// its reports freezes while the simulation keeps running.
class LosesReports final : public Forwarding {
 public:
  LosesReports(robot::RobotBackend& inner, double live_for)
      : Forwarding(inner), live_for_(live_for) {}
  robot::RobotState Report() override {
    robot::RobotState s = inner_.Report();
    if (inner_.now() > live_for_) {
      if (!frozen_) frozen_ = s;
      return *frozen_;
    }
    return s;
  }
  void Stop() override {
    stopped_at_ = inner_.now();
    inner_.Stop();
  }
  double stopped_at() const { return stopped_at_; }

 private:
  double live_for_;
  std::optional<robot::RobotState> frozen_;
  double stopped_at_ = -1;
};

TEST(ExecutiveTest, ALostReportStopsTheRobotWithinTheWatchdogTimeAndTheLogParses) {
  sim::TaskLayout layout;
  const auto dir = S4Folder("saki_executive_watchdog", 0, &layout);
  sim::World world = sim::LoadTaskWorld(layout, dir / "world");
  sim::MujocoBackend backend(world);
  LosesReports robot(backend, 1.0);
  sim::SimulatedCamera camera(world, layout, 3);
  ExecutiveOptions options;
  RunResult r;
  {
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), robot, camera, log, options);
    r = RunS4(executive);
  }
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.failure.find("watchdog"), std::string::npos) << r.failure;
  ASSERT_GT(robot.stopped_at(), 0) << "the robot must be stopped";
  EXPECT_LE(robot.stopped_at(), 1.0 + options.report_timeout + 2 * options.tick);
  // Every line of the log is one JSON record; the last says how the run ended.
  std::ifstream in(dir / "run.log.jsonl");
  std::string line, last;
  int records = 0;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    EXPECT_TRUE(j.contains("type") && j.contains("time"));
    last = j["type"];
    ++records;
  }
  EXPECT_GT(records, 1);
  EXPECT_EQ(last, "outcome");
}

// Reports every gripper that settles after a close command as held 12 mm wider than its open
// width, as the fingers of a pad caught on a table's edge are (S5 seed 50).
class BlocksTheFingers final : public Forwarding {
 public:
  BlocksTheFingers(robot::RobotBackend& inner, double open_width)
      : Forwarding(inner), open_width_(open_width) {}
  robot::RobotState Report() override {
    robot::RobotState s = inner_.Report();
    for (robot::RobotEvent& e : s.events) {
      if (e.kind == robot::RobotEvent::Kind::kGripperCommand)
        closing_ = e.value < 0.5 * open_width_;
      if (e.kind == robot::RobotEvent::Kind::kGripperSettled && closing_) {
        e.value = open_width_ + 0.012;
      }
    }
    return s;
  }
  void Stop() override {
    stopped_ = true;
    inner_.Stop();
  }
  bool stopped() const { return stopped_; }

 private:
  double open_width_;
  bool closing_ = false;
  bool stopped_ = false;
};

// A gripper told to close that settles wider than it opens holds nothing: the run fails there,
// says so, and stops the robot (before, the executive carried on with an empty gripper).
TEST(ExecutiveTest, FingersHeldOpenAtTheGraspAreAMissedGrasp) {
  sim::TaskLayout layout;
  const auto dir = S4Folder("saki_executive_blocked_grip", 0, &layout);
  sim::World world = sim::LoadTaskWorld(layout, dir / "world");
  sim::MujocoBackend backend(world);
  BlocksTheFingers robot(backend, world.robot().arms().front().max_opening);
  sim::SimulatedCamera camera(world, layout, 3);
  RunResult r;
  {
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), robot, camera, log, ExecutiveOptions{});
    r = RunS4(executive);
  }
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.failure.find("drop: the gripper closed on can_1 settled at 112.0 mm"),
            std::string::npos)
      << r.failure;
  EXPECT_TRUE(robot.stopped());
}

// Records every plan sent, then forwards it.
class Recording final : public Forwarding {
 public:
  explicit Recording(robot::RobotBackend& inner) : Forwarding(inner) {}
  void Send(const robot::TimedPlan& plan, double switch_time) override {
    inner_.Send(plan, switch_time);
    sent.push_back({plan, switch_time});
  }
  struct Sent {
    robot::TimedPlan plan;
    double switch_time;
  };
  std::vector<Sent> sent;
};

// The camera, plus one scripted observation: at its first poll from `at` on, the bin reported
// 7 cm (+x) from the executive's current estimate, precisely, whether or not the camera sees the
// bin then (while the robot carries the can the arm mostly hides it); the camera's own bin
// observations from then on are dropped, so the shift stands.
class ShiftsTheBin final : public scene::ObservationSource {
 public:
  ShiftsTheBin(scene::ObservationSource& inner, const sim::World& world, double at)
      : inner_(inner), world_(world), at_(at) {}
  void Watch(const Executive* executive) { executive_ = executive; }
  std::vector<scene::Observation> Poll() override {
    std::vector<scene::Observation> out;
    const bool after = world_.time() >= at_;
    for (scene::Observation& o : inner_.Poll()) {
      if (o.class_name == "bin" && after) continue;
      out.push_back(o);
    }
    if (after && !shifted_ && executive_ != nullptr &&
        executive_->estimator().scene().has("bin_1")) {
      const scene::Entity& bin = executive_->estimator().scene().entity("bin_1");
      scene::Observation o;
      o.time = world_.time();
      o.source = "head_left";
      o.class_name = "bin";
      o.geometry = bin.geometry;
      before = bin.estimate.pose.translation();
      o.pose = core::SE3(bin.estimate.pose.rotation(), before + Eigen::Vector3d(0.07, 0, 0));
      o.covariance = scene::Matrix6d::Identity() * 1e-10;
      o.covariance(5, 5) = scene::kUnobservedVariance;
      o.distance = 1.5;
      out.push_back(o);
      shifted_ = true;
      shift_time = o.time;
    }
    return out;
  }
  Eigen::Vector3d before = Eigen::Vector3d::Zero();
  double shift_time = -1;

 private:
  scene::ObservationSource& inner_;
  const sim::World& world_;
  double at_;
  const Executive* executive_ = nullptr;
  bool shifted_ = false;
};

std::vector<nlohmann::json> ReadLog(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<nlohmann::json> records;
  std::string line;
  while (std::getline(in, line)) records.push_back(nlohmann::json::parse(line));
  return records;
}

TEST(ExecutiveTest, AScriptedBinShiftRetargetsTheActivatedPlanAndKeepsTheCommittedPrefix) {
  sim::TaskLayout layout;
  const auto dir = S4Folder("saki_executive_shift", 0, &layout);
  sim::World world = sim::LoadTaskWorld(layout, dir / "world");
  sim::MujocoBackend backend(world);
  Recording robot(backend);
  // A noise-free camera: the test is about the scripted shift, not the estimator's jitter (with
  // noise the plan before the shift was made for an estimate up to replan_threshold away).
  sim::SimulatedCamera::Options quiet;
  quiet.outlier_probability = 0;
  quiet.confusion_probability = 0;
  quiet.lateral_a = quiet.lateral_b = quiet.depth_c = quiet.depth_e = quiet.depth_bias = 0;
  quiet.yaw_sigma = 1e-4;
  sim::SimulatedCamera real(world, layout, 5, quiet);
  // Early in the transport (the grasp is at ~8 s). From 12 s on, with the skill recovered from
  // video, every replan for the 7 cm shift is timing_infeasible (the arm's motion at the boundary
  // carries a joint 0.05-0.3 rad past the revised path) and the source plan runs on unrevised.
  ShiftsTheBin camera(real, world, 10.0);
  RunResult r;
  {
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), robot, camera, log);
    camera.Watch(&executive);
    r = RunS4(executive);
  }
  ASSERT_GT(camera.shift_time, 0) << "the run ended before the shift time";
  const std::vector<nlohmann::json> log = ReadLog(dir / "run.log.jsonl");
  // The revision the shift made, the replan that consumed it, and its activation.
  int shifted_revision = -1;
  for (const nlohmann::json& j : log) {
    if (j["type"] == "estimate" && j["entity"] == "bin_1" && j["time"] >= camera.shift_time &&
        shifted_revision < 0) {
      shifted_revision = j["revision"];
    }
  }
  ASSERT_GE(shifted_revision, 0) << "the shift made no revision";
  auto vec = [](const nlohmann::json& f) {
    return Eigen::Vector3d(f[0].get<double>(), f[1].get<double>(), f[2].get<double>());
  };
  Eigen::Vector3d before_target = Eigen::Vector3d::Zero(), after_target = before_target;
  double promoted = -1;  // the plan of the first replan that consumed the shift
  bool consumed = false, activated = false;
  for (const nlohmann::json& j : log) {
    const double t = j["time"].get<double>();
    if (j["type"] == "promotion" && t < camera.shift_time) before_target = vec(j["final_target"]);
    if (t < camera.shift_time) continue;
    if (!consumed && j["type"] == "solve_request" && j.value("kind", "") == "replan") {
      consumed = j["consumed:bin_1"].get<int>() >= shifted_revision;
    } else if (consumed && promoted < 0 && j["type"] == "promotion") {
      promoted = j["plan"].get<double>();
      after_target = vec(j["final_target"]);
    } else if (promoted > 0 && j["type"] == "activation" && j["plan"].get<double>() == promoted) {
      activated = true;
    }
  }
  EXPECT_TRUE(consumed) << "no replan consumed the shifted revision";
  ASSERT_GT(promoted, 0) << "no replan after the shift was promoted";
  EXPECT_TRUE(activated) << "the robot never reported the replacement active";
  const Eigen::Vector3d moved = after_target - before_target;
  std::printf("final object target moved (%.4f, %.4f, %.4f) m\n", moved.x(), moved.y(), moved.z());
  EXPECT_NEAR(moved.head<2>().norm(), 0.07, 0.005);
  EXPECT_NEAR(moved.x(), 0.07, 0.005);
  EXPECT_NEAR(moved.z(), 0.0, 1e-9) << "height unchanged";
  // Every replacement equals the plan it replaced up to its switch time, bit for bit.
  for (std::size_t i = 1; i < robot.sent.size(); ++i) {
    const robot::TimedPlan &a = robot.sent[i - 1].plan, &b = robot.sent[i].plan;
    if (a.start_time != b.start_time) continue;  // a new invocation or the scan: not a replacement
    const double tau = robot.sent[i].switch_time - b.start_time;
    for (std::size_t k = 0; k < a.t.size() && a.t[k] <= tau; ++k) {
      ASSERT_LT(k, b.t.size());
      ASSERT_EQ(a.t[k], b.t[k]) << "plan " << b.id << " sample " << k;
      ASSERT_EQ(a.z[k], b.z[k]) << "plan " << b.id << " sample " << k;
      ASSERT_EQ(a.zdot[k], b.zdot[k]) << "plan " << b.id << " sample " << k;
    }
  }
  std::printf("outcome: %s\n", r.completed ? "completed" : r.failure.c_str());
}

// A robot whose base does not move under the first plan that drives it more than half a metre (a
// chassis caught on something): its base entries are held at the plan's start, at rest; later
// plans are followed as sent.
class HoldsTheBase final : public Forwarding {
 public:
  explicit HoldsTheBase(robot::RobotBackend& inner) : Forwarding(inner) {}
  void Send(const robot::TimedPlan& plan, double switch_time) override {
    const bool drives = (plan.z.back().head<2>() - plan.z.front().head<2>()).norm() > 0.5;
    if (held_plan != 0 || !drives) {
      inner_.Send(plan, switch_time);
      return;
    }
    held_plan = plan.id;
    robot::TimedPlan stuck = plan;
    for (std::size_t i = 0; i < stuck.z.size(); ++i) {
      stuck.z[i].head<3>() = plan.z.front().head<3>();
      stuck.zdot[i].head<3>().setZero();
    }
    inner_.Send(stuck, switch_time);
  }
  std::uint64_t held_plan = 0;  ///< the plan whose base it held (plan ids start at 1), or 0
};

// Before the grasp a base that falls ExecutiveOptions::base_held_back behind its plan is held
// back: the log says so once for the plan, with both poses, and the missed grasp that follows
// names it in its cause.
TEST(ExecutiveTest, ABaseHeldBackBeforeTheGraspIsLoggedAndNamedInTheMiss) {
  sim::TaskLayout layout;
  const auto dir = S4Folder("saki_executive_held_base", 0, &layout);
  sim::World world = sim::LoadTaskWorld(layout, dir / "world");
  sim::MujocoBackend backend(world);
  HoldsTheBase robot(backend);
  sim::SimulatedCamera camera(world, layout, 3);
  const ExecutiveOptions options;
  RunResult r;
  {
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), robot, camera, log, options);
    r = RunS4(executive);
  }
  ASSERT_GT(robot.held_plan, 0u) << "no plan drove the base";
  int held = 0;
  for (const nlohmann::json& j : ReadLog(dir / "run.log.jsonl")) {
    if (j["type"] != "base_held_back") continue;
    ++held;
    EXPECT_EQ(j["plan"].get<double>(), static_cast<double>(robot.held_plan));
    EXPECT_GT(j["distance"].get<double>(), options.base_held_back);
    const auto& planned = j["planned"];
    const auto& measured = j["measured"];
    const double dx = planned[0].get<double>() - measured[0].get<double>();
    const double dy = planned[1].get<double>() - measured[1].get<double>();
    EXPECT_NEAR(std::hypot(dx, dy), j["distance"].get<double>(), 1e-9);
  }
  EXPECT_EQ(held, 1);
  EXPECT_FALSE(r.completed);
  EXPECT_NE(r.failure.find("drop: the gripper closed to"), std::string::npos) << r.failure;
  EXPECT_NE(r.failure.find("the base was held back before the grasp"), std::string::npos)
      << r.failure;
  std::printf("cause: %s\n", r.failure.c_str());
}

// A replan short of its revised targets replaces the active plan only when it is nearer to them
// (by the margin), clear of the scene, followable from the boundary and meets the orientations;
// never when the option is negative, and a replan of another status is not judged here.
TEST(ExecutiveTest, AShortReplanIsAdoptedOnlyWhenNearerClearAndFollowable) {
  ExecutiveOptions o;
  wholebody::Summary short_one;
  short_one.status = wholebody::Status::kUnreachable;
  short_one.max_position_error = 0.008;
  short_one.max_angle_error = 0.01;
  short_one.max_penetration = 0.0;
  short_one.start_excursion = 0.01;
  EXPECT_TRUE(ShortReplanUsable(short_one, o));
  EXPECT_TRUE(AdoptsShortReplan(short_one, 0.03, o));    // the active plan misses by 3 cm
  EXPECT_FALSE(AdoptsShortReplan(short_one, 0.009, o));  // within the margin: keep the active
  wholebody::Summary s = short_one;
  s.max_penetration = o.solve.penetration_tolerance + 0.001;
  EXPECT_FALSE(AdoptsShortReplan(s, 0.03, o)) << "in collision";
  s = short_one;
  s.start_excursion = o.solve.max_start_excursion + 0.01;
  EXPECT_FALSE(AdoptsShortReplan(s, 0.03, o)) << "not followable";
  s = short_one;
  s.max_angle_error = o.solve.angle_tolerance + 0.01;
  EXPECT_FALSE(AdoptsShortReplan(s, 0.03, o)) << "orientation off";
  s = short_one;
  s.status = wholebody::Status::kNotConverged;
  EXPECT_FALSE(ShortReplanUsable(s, o));
  EXPECT_FALSE(AdoptsShortReplan(s, 0.03, o));
  ExecutiveOptions never = o;
  never.adopt_closer_replans = -1;
  EXPECT_FALSE(AdoptsShortReplan(short_one, 0.03, never));
}

// A run killed mid-way leaves a log whose every line is a complete record (written and flushed
// record by record), and `saki log plot` draws it.
TEST(ExecutiveTest, AKilledRunsLogParsesUpToItsLastRecord) {
  sim::TaskLayout layout;
  const auto dir = S4Folder("saki_executive_killed", 1, &layout);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the run, until it is killed
    sim::World world = sim::LoadTaskWorld(layout, dir / "world");
    sim::MujocoBackend backend(world);
    sim::SimulatedCamera camera(world, layout, 1);
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), backend, camera, log);
    RunS4(executive);
    _exit(0);
  }
  // Kill it once it has written a good part of its log.
  for (int i = 0; i < 400; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::error_code ec;
    const auto size = std::filesystem::file_size(dir / "run.log.jsonl", ec);
    if (!ec && size > 20000) break;
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before it was killed";
  std::ifstream in(dir / "run.log.jsonl");
  std::string line;
  int records = 0;
  while (std::getline(in, line)) {
    EXPECT_NO_THROW(nlohmann::json::parse(line)) << "line " << records + 1;
    ++records;
  }
  EXPECT_GT(records, 10);
  EXPECT_NO_THROW(PlotRunLog(dir / "run.log.jsonl", dir / "plots"));
  EXPECT_TRUE(std::filesystem::exists(dir / "plots" / "visual_update.svg"));
}

}  // namespace
}  // namespace saki::execution

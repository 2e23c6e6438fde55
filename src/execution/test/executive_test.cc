#include "execution/executive.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/assets.h"
#include "sim/mujoco_backend.h"
#include "sim/simulated_camera.h"
#include "sim/task_world.h"

namespace saki::execution {
namespace {

// A robot whose reports stop arriving after `live_for` seconds (a lost connection): the clock in
// its reports freezes while the simulation keeps running.
class LosesReports final : public robot::RobotBackend {
 public:
  LosesReports(robot::RobotBackend& inner, double live_for) : inner_(inner), live_for_(live_for) {}
  void Send(const robot::TimedPlan& plan, double switch_time) override {
    inner_.Send(plan, switch_time);
  }
  robot::RobotState Report() override {
    robot::RobotState s = inner_.Report();
    if (inner_.now() > live_for_) {
      if (!frozen_) frozen_ = s;
      return *frozen_;
    }
    return s;
  }
  void Advance(double seconds) override { inner_.Advance(seconds); }
  void Stop() override {
    stopped_at_ = inner_.now();
    inner_.Stop();
  }
  double now() const override { return inner_.now(); }
  double stopped_at() const { return stopped_at_; }

 private:
  robot::RobotBackend& inner_;
  double live_for_;
  std::optional<robot::RobotState> frozen_;
  double stopped_at_ = -1;
};

TEST(ExecutiveTest, ALostReportStopsTheRobotWithinTheWatchdogTimeAndTheLogParses) {
  const sim::TaskLayout layout = sim::MakeLayout("s4", 0);
  const auto dir = std::filesystem::temp_directory_path() / "saki_executive_watchdog";
  std::filesystem::remove_all(dir);
  sim::WriteTaskWorld(layout, dir / "world");
  sim::World world = sim::LoadTaskWorld(layout, dir / "world");
  sim::MujocoBackend backend(world);
  LosesReports robot(backend, 1.0);
  sim::SimulatedCamera camera(world, layout, 3);
  ExecutiveOptions options;
  RunResult r;
  {
    RunLog log(dir / "run.log.jsonl");
    Executive executive(world.robot(), robot, camera, log, options);
    r = executive.Run(assembly::LoadGoal(core::AssetPath("goals/s4.goal.json")),
                      assembly::LoadSkillDirectory(core::AssetPath("skills")),
                      skill::LoadObjectModels(core::AssetPath("objects")));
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

}  // namespace
}  // namespace saki::execution

#include "eval/trial.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <numbers>

#include "assembly/assembly.h"
#include "core/assets.h"
#include "core/error.h"
#include "core/format.h"
#include "execution/run_log.h"
#include "grounding/targets.h"
#include "robot/start_file.h"
#include "scene/scene.h"
#include "sim/image.h"
#include "sim/renderer.h"
#include "sim/simulated_camera.h"
#include "sim/task_world.h"
#include "wholebody/plan_file.h"
#include "wholebody/plots.h"

namespace saki::eval {

std::string CauseClass(const std::string& cause) {
  const std::size_t end = cause.find_first_of(":(");
  std::string c = cause.substr(0, end);
  while (!c.empty() && c.back() == ' ') c.pop_back();
  return c;
}

TrialResult RunTrial(const TrialOptions& o) {
  const auto started = std::chrono::steady_clock::now();
  const sim::TaskLayout layout = sim::MakeLayout(o.world, o.seed);
  sim::WriteTaskWorld(layout, o.out / "world");
  sim::World world = sim::LoadTaskWorld(layout, o.out / "world");
  sim::MujocoBackend backend(world);
  sim::SimulatedCamera camera(world, layout, o.seed * 7919 + 1);
  execution::RunLog log(o.out / "run.log.jsonl");
  execution::ExecutiveOptions options;
  options.visual_updates = o.visual_updates;
  options.grounding.reference = o.reference;

  // Key frames: overview (left) beside the head camera (right), 320 × 240 each.
  std::unique_ptr<sim::Renderer> renderer;
  std::vector<sim::RgbImage> frames;
  auto snapshot = [&](const std::string& label) {
    if (!renderer) return;
    sim::RgbImage overview, head;
    renderer->Render(world.data(), world.CameraId("overview"), &overview, nullptr, nullptr);
    renderer->Render(world.data(), world.CameraId("head_left"), &head, nullptr, nullptr);
    sim::RgbImage pair(overview.width * 2, overview.height, 3);
    for (int v = 0; v < overview.height; ++v) {
      for (int u = 0; u < overview.width; ++u) {
        for (int c = 0; c < 3; ++c) {
          pair.at(u, v, c) = overview.at(u, v, c);
          pair.at(u + overview.width, v, c) = head.at(u, v, c);
        }
      }
    }
    const std::string name = core::Format("%02zu.png", frames.size());
    sim::WritePng(o.render / name, pair);
    if (o.print_key_frames) {
      std::printf("key frame %s: %s at %.2f s\n", name.c_str(), label.c_str(), backend.now());
    }
    frames.push_back(std::move(pair));
  };
  // The truth trace: every free object's pose, the robot's configuration (Model::config_names()
  // order), the grippers' openings and their TCP poses (from the simulator's joint positions).
  std::unique_ptr<execution::RunLog> trace;
  std::vector<std::pair<std::string, int>> free_bodies;
  auto pose_entry = [](const core::SE3& X) {  // position, then quaternion w, x, y, z
    const Eigen::Quaterniond q = X.rotation().ToQuaternion();
    return Eigen::VectorXd(
        (Eigen::VectorXd(7) << X.translation(), q.w(), q.x(), q.y(), q.z()).finished());
  };
  auto write_truth = [&] {
    if (!trace) return;
    execution::LogRecord r("truth", backend.now());
    for (const auto& [name, id] : free_bodies) r.Add(name, pose_entry(world.BodyPose(id)));
    const Eigen::VectorXd z = world.Configuration();
    r.Add("z", z);
    for (int arm = 0; arm < static_cast<int>(world.robot().arms().size()); ++arm) {
      r.Add(core::Format("gripper%d", arm), world.GripperOpening(arm));
      r.Add(core::Format("tcp%d", arm),
            pose_entry(world.robot().Pose(world.robot().arms()[arm].tcp, z)));
    }
    std::string contacts;  // "body/body distance-mm", the deepest per pair
    std::map<std::pair<std::string, std::string>, double> deepest;
    for (const sim::World::Contact& c : world.Contacts()) {
      auto [it, fresh] = deepest.try_emplace({c.body1, c.body2}, c.distance);
      if (!fresh) it->second = std::min(it->second, c.distance);
    }
    for (const auto& [pair, d] : deepest) {
      contacts += core::Format("%s%s/%s %.1f", contacts.empty() ? "" : "; ", pair.first.c_str(),
                               pair.second.c_str(), 1e3 * d);
    }
    r.Add("contacts", contacts);
    trace->Write(r);
  };
  if (!o.truth_trace.empty()) {
    trace = std::make_unique<execution::RunLog>(o.truth_trace);
    for (const sim::TaskObject& obj : layout.objects) {
      if (obj.free) free_bodies.emplace_back(obj.body, world.BodyId(obj.body));
    }
    double next_truth = 0;  // every 0.1 s of robot time, scans included
    options.on_tick = [&, next_truth](const robot::RobotState& state) mutable {
      if (state.time + 1e-9 < next_truth) return;
      next_truth = state.time + 0.1;
      write_truth();
    };
  }
  if (!o.plans.empty()) {
    std::filesystem::create_directories(o.plans);
    options.on_plan = [&](const execution::SentPlan& sent) {
      const robot::Model& model = world.robot();
      const std::filesystem::path stem =
          o.plans / core::Format("plan_%llu", static_cast<unsigned long long>(sent.id));
      wholebody::PlanFile file;
      file.robot = (o.out / "world" / "robot.xml").string();
      file.joint_names.assign(model.config_names().begin() + 3, model.config_names().end());
      file.invocations.push_back(wholebody::ToPlanned(model, *sent.plan, *sent.targets, 0));
      wholebody::SavePlanFile(stem.string() + ".plan.json", file);
      grounding::Targets targets;
      targets.format = grounding::kTargetsFormat;
      targets.invocations.push_back(*sent.targets);
      grounding::SaveTargets(stem.string() + ".targets.json", targets);
      scene::SaveScene(stem.string() + ".scene.json", *sent.scene);
      robot::RobotStart start;
      const Eigen::VectorXd& z0 = sent.plan->z.front();
      start.x = z0[0];
      start.y = z0[1];
      start.yaw = std::remainder(z0[2], 2 * std::numbers::pi);  // scans leave it unwrapped
      start.configuration = z0;
      robot::SaveRobotStart(stem.string() + ".robot-state.json", start);
      wholebody::WritePlanPlots(stem.string() + "_plots", model, {*sent.plan}, {sent.targets},
                                *sent.scene);
    };
  }
  if (!o.render.empty()) {
    std::filesystem::create_directories(o.render);
    renderer = std::make_unique<sim::Renderer>(world.model(), 320, 240);
    options.key_period = o.render_every;
    options.on_key_moment = [&](const robot::RobotState&, const std::string& label) {
      snapshot(label);
    };
  }
  execution::Executive executive(world.robot(), backend, camera, log, options);
  const assembly::Goal goal =
      assembly::LoadGoal(core::AssetPath("goals/" + o.world + ".goal.json"));
  const std::filesystem::path skills = o.skills.empty() ? core::AssetPath("skills") : o.skills;
  const std::filesystem::path objects = o.objects.empty() ? core::AssetPath("objects") : o.objects;

  TrialResult out;
  out.run =
      executive.Run(goal, assembly::LoadSkillDirectory(skills), skill::LoadObjectModels(objects));
  out.cause = out.run.failure;
  // The world's check, after the objects come to rest (up to 5 s); a failed run's cause stands,
  // its stages are still read.
  for (double waited = 0; waited < 5.0 && !sim::Resting(layout, world); waited += 0.1) {
    backend.Advance(0.1);
  }
  write_truth();
  const sim::TaskCheck check = sim::CheckTask(layout, world);
  out.check = check.detail;
  out.stages = check.stages;
  if (out.run.completed && !check.success) out.cause = "missed target: " + check.detail;
  out.success = out.cause.empty();
  out.cause_class = out.success ? "" : CauseClass(out.cause);
  snapshot("end");
  if (!frames.empty()) {  // the strip: every key frame pair, top to bottom
    sim::RgbImage strip(frames[0].width, frames[0].height * static_cast<int>(frames.size()), 3);
    for (std::size_t f = 0; f < frames.size(); ++f) {
      std::copy(frames[f].data.begin(), frames[f].data.end(),
                strip.data.begin() + static_cast<std::ptrdiff_t>(f * frames[f].data.size()));
    }
    sim::WritePng(o.render / "keyframes.png", strip);
  }
  out.tracking = backend.tracking();
  if (out.tracking.max_joint_index >= 0) {
    out.worst_joint = world.robot().config_names()[out.tracking.max_joint_index];
  }
  out.log = log.file();
  out.log_records = log.records();
  out.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return out;
}

}  // namespace saki::eval

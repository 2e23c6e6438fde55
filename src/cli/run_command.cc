#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "assembly/assembly.h"
#include "cli/commands.h"
#include "core/assets.h"
#include "execution/executive.h"
#include "execution/run_log.h"
#include "sim/image.h"
#include "sim/mujoco_backend.h"
#include "sim/renderer.h"
#include "sim/simulated_camera.h"
#include "sim/task_world.h"

namespace saki::cli {

void AddRunCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run one closed-loop trial in a seeded task world: scan, assemble, plan, execute with visual "
      "updates; prints `outcome: success` or `outcome: failure (<cause>)` (exit 0 when the trial "
      "ran, whatever its outcome; 1 on an error) and writes the run log");
  struct Options {
    std::string world = "s4";
    std::uint64_t seed = 0;
    bool no_visual_updates = false;
    std::string out;
    std::string skills, objects;
    std::string render;
    double render_every = 0;
  };
  auto o = std::make_shared<Options>();
  o->skills = core::AssetPath("skills").string();
  o->objects = core::AssetPath("objects").string();
  cmd->add_option("--world", o->world, "Task world")
      ->check(CLI::IsMember(sim::TaskNames()))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Layout and sensor-noise seed")->capture_default_str();
  cmd->add_flag("--no-visual-updates", o->no_visual_updates,
                "Never revise a plan after it started (the ablation)");
  cmd->add_option("-o,--out", o->out, "Output folder (default out/run/<world>_<seed>)");
  cmd->add_option("--render", o->render,
                  "Folder for key-frame PNGs (overview and head camera at each key moment) and "
                  "their strip, keyframes.png");
  cmd->add_option("--render-every", o->render_every,
                  "With --render: also a key frame every this many seconds of robot time")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--skills", o->skills, "Folder of prepared skills")->capture_default_str();
  cmd->add_option("--objects", o->objects, "Folder of object models")->capture_default_str();
  cmd->callback([o] {
    const std::filesystem::path dir =
        o->out.empty()
            ? std::filesystem::path("out/run") / (o->world + "_" + std::to_string(o->seed))
            : std::filesystem::path(o->out);
    const sim::TaskLayout layout = sim::MakeLayout(o->world, o->seed);
    sim::WriteTaskWorld(layout, dir / "world");
    sim::World world = sim::LoadTaskWorld(layout, dir / "world");
    sim::MujocoBackend backend(world);
    sim::SimulatedCamera camera(world, layout, o->seed * 7919 + 1);
    execution::RunLog log(dir / "run.log.jsonl");
    execution::ExecutiveOptions options;
    options.visual_updates = !o->no_visual_updates;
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
      char name[64];
      std::snprintf(name, sizeof(name), "%02zu.png", frames.size());
      sim::WritePng(std::filesystem::path(o->render) / name, pair);
      std::printf("key frame %s: %s at %.2f s\n", name, label.c_str(), backend.now());
      frames.push_back(std::move(pair));
    };
    if (!o->render.empty()) {
      std::filesystem::create_directories(o->render);
      renderer = std::make_unique<sim::Renderer>(world.model(), 320, 240);
      options.key_period = o->render_every;
      options.on_key_moment = [&](const robot::RobotState&, const std::string& label) {
        snapshot(label);
      };
    }
    execution::Executive executive(world.robot(), backend, camera, log, options);
    const assembly::Goal goal =
        assembly::LoadGoal(core::AssetPath("goals/" + o->world + ".goal.json"));
    const execution::RunResult r = executive.Run(goal, assembly::LoadSkillDirectory(o->skills),
                                                 skill::LoadObjectModels(o->objects));
    std::string cause = r.failure;
    if (r.completed) {
      // Let the objects come to rest (up to 5 s) before the check.
      sim::TaskCheck check = sim::CheckTask(layout, world);
      for (double waited = 0; waited < 5.0 && !sim::Resting(layout, world); waited += 0.1) {
        backend.Advance(0.1);
      }
      check = sim::CheckTask(layout, world);
      std::printf("check: %s\n", check.detail.c_str());
      if (!check.success) cause = "missed target: " + check.detail;
    }
    snapshot("end");
    if (!frames.empty()) {  // the strip: every key frame pair, top to bottom
      sim::RgbImage strip(frames[0].width, frames[0].height * static_cast<int>(frames.size()), 3);
      for (std::size_t f = 0; f < frames.size(); ++f) {
        std::copy(frames[f].data.begin(), frames[f].data.end(),
                  strip.data.begin() + static_cast<std::ptrdiff_t>(f * frames[f].data.size()));
      }
      sim::WritePng(std::filesystem::path(o->render) / "keyframes.png", strip);
    }
    std::vector<double> ms = r.replan_ms;
    std::sort(ms.begin(), ms.end());
    std::printf(
        "run: %d invocation(s) completed, %.1f s of robot time, initial solve %.1f ms, "
        "%d replan(s) (%d failed)",
        r.invocations_completed, r.robot_time, r.initial_solve_ms, r.replans, r.replans_failed);
    if (!ms.empty()) {
      std::printf(", replan median %.2f ms, p99 %.2f ms", ms[ms.size() / 2],
                  ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * ms.size()))]);
    }
    const sim::TrackingStats& tr = backend.tracking();
    std::printf(
        "\ntracking: base max %.3f m (RMS %.3f), yaw max %.3f rad, joints max %.3f rad "
        "(RMS %.3f; %s at %.2f s)\n",
        tr.max_base_position, tr.rms_base_position, tr.max_base_yaw, tr.max_joint, tr.rms_joint,
        tr.max_joint_index >= 0 ? world.robot().config_names()[tr.max_joint_index].c_str() : "-",
        tr.max_joint_time);
    std::printf("log: %s (%ld records)\n", log.file().c_str(), log.records());
    if (cause.empty()) {
      std::printf("outcome: success\n");
    } else {
      std::printf("outcome: failure (%s)\n", cause.c_str());
    }
  });
}

}  // namespace saki::cli

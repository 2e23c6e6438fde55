#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "assembly/assembly.h"
#include "cli/commands.h"
#include "core/assets.h"
#include "core/error.h"
#include "grounding/compile.h"
#include "grounding/plots.h"
#include "robot/start_file.h"
#include "scene/scene.h"
#include "skill/object_model.h"
#include "wholebody/plan_file.h"
#include "wholebody/plots.h"
#include "wholebody/wholebody.h"

// `saki assemble` (goal → ordered, bound invocations), `saki ground` (invocations → targets) and
// `saki plan` (targets → timed whole-body plans).
namespace saki::cli {
namespace {

namespace fs = std::filesystem;

std::string Bindings(const assembly::Invocation& inv) {
  std::string out;
  for (const assembly::Binding& b : inv.bindings) {
    if (!out.empty()) out += ", ";
    out += b.role + "=" + b.entity + (b.part ? "." + *b.part : "");
  }
  return out;
}

std::string Count(std::size_t n, const char* what) {
  return std::to_string(n) + " " + what + (n == 1 ? "" : "s");
}

void AddAssemble(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "assemble",
      "Assemble a goal into an ordered sequence of skill invocations bound to scene entities "
      "(exit 1, nothing written, when the goal cannot be assembled)");
  struct Options {
    std::string scene, goal, skills, robot_state, out;
  };
  auto o = std::make_shared<Options>();
  o->skills = core::AssetPath("skills").string();
  cmd->add_option("--scene", o->scene, "Scene (*.scene.json)")->required();
  cmd->add_option("--goal", o->goal, "Goal (*.goal.json)")->required();
  cmd->add_option("--skills", o->skills, "Folder of skill assets (*.skill.json)")
      ->capture_default_str();
  cmd->add_option("--robot-state", o->robot_state,
                  "Where the robot starts (*.robot-state.json; default the origin): breaks "
                  "ordering ties by travel distance");
  cmd->add_option("-o,--output", o->out, "Sequence to write (*.sequence.json)")->required();
  cmd->callback([o] {
    const scene::Scene scene = scene::LoadScene(o->scene);
    const assembly::Goal goal = assembly::LoadGoal(o->goal);
    assembly::AssemblyOptions options;
    if (!o->robot_state.empty()) {
      const robot::RobotStart start = robot::LoadRobotStart(o->robot_state);
      options.start = {start.x, start.y};
    }
    assembly::Sequence seq =
        assembly::Assemble(scene, goal, assembly::LoadSkillDirectory(o->skills), options);
    // Asset files are written relative to the sequence file, so the two can move together.
    const fs::path base = fs::absolute(fs::path(o->out)).parent_path();
    for (assembly::Invocation& inv : seq.invocations) {
      inv.asset_file = fs::proximate(fs::absolute(inv.asset_file), base).string();
    }
    assembly::SaveSequence(o->out, seq);
    std::printf("%s: %s\n", o->out.c_str(), Count(seq.invocations.size(), "invocation").c_str());
    for (const assembly::Invocation& inv : seq.invocations) {
      std::printf("  %-20s %-8s %s; %s arm%s%s, then %s\n", inv.id.c_str(), inv.predicate.c_str(),
                  Bindings(inv).c_str(), skill::ArmName(inv.arm),
                  inv.supporting_arm ? ", supported by the " : "",
                  inv.supporting_arm ? skill::ArmName(*inv.supporting_arm) : "",
                  inv.terminal_gripper == skill::GripperIntent::kHold ? "hold" : "release");
    }
    std::printf("  %s\n", seq.notes.c_str());
  });
}

const char* KindName(grounding::TargetKind kind) {
  switch (kind) {
    case grounding::TargetKind::kRigidTransport:
      return "rigid transport";
    case grounding::TargetKind::kWiping:
      return "wiping";
    case grounding::TargetKind::kArticulated:
      return "articulated";
  }
  return "?";
}

void AddGround(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "ground",
      "Compile an assembled sequence against the scene into world-frame object and TCP targets "
      "with their contact schedule (exit 1, nothing written, on any invocation that cannot be "
      "grounded)");
  struct Options {
    std::string sequence, scene, robot_state, objects, out, plot;
    double stroke_overlap = 0.8;
  };
  auto o = std::make_shared<Options>();
  o->objects = core::AssetPath("objects").string();
  cmd->add_option("--sequence", o->sequence, "Sequence (*.sequence.json, from saki assemble)")
      ->required();
  cmd->add_option("--scene", o->scene, "Scene (*.scene.json)")->required();
  cmd->add_option("--robot-state", o->robot_state,
                  "Where the robot starts (*.robot-state.json; default the origin): the side "
                  "grasps of symmetric objects approach from");
  cmd->add_option("--objects", o->objects, "Folder of object models (*.object.json)")
      ->capture_default_str();
  cmd->add_option("--stroke-overlap", o->stroke_overlap,
                  "Wiping: row spacing as a fraction of the tool's width")
      ->check(CLI::Range(0.1, 1.0))
      ->capture_default_str();
  cmd->add_option("-o,--output", o->out, "Targets to write (*.targets.json)")->required();
  cmd->add_option("--plot", o->plot, "Also write an SVG of the targets (top view and heights)");
  cmd->callback([o] {
    assembly::Sequence seq = assembly::LoadSequence(o->sequence);
    const fs::path base = fs::absolute(fs::path(o->sequence)).parent_path();
    for (assembly::Invocation& inv : seq.invocations) {
      if (fs::path(inv.asset_file).is_relative()) inv.asset_file = (base / inv.asset_file).string();
    }
    const scene::Scene scene = scene::LoadScene(o->scene);
    grounding::GroundingOptions options;
    options.stroke_overlap = o->stroke_overlap;
    if (!o->robot_state.empty()) {
      const robot::RobotStart start = robot::LoadRobotStart(o->robot_state);
      options.robot_position = {start.x, start.y};
    }
    const grounding::Targets targets =
        grounding::CompileSequence(seq, scene, skill::LoadObjectModels(o->objects), options);
    grounding::SaveTargets(o->out, targets);
    std::printf("%s: %s\n", o->out.c_str(),
                Count(targets.invocations.size(), "invocation").c_str());
    for (const grounding::InvocationTargets& t : targets.invocations) {
      std::printf(
          "  %-20s %-15s %3zu samples  a = [%.3f, %.3f, %.3f]  g = [%.3f, %.3f, %.3f]  "
          "%s\n",
          t.invocation.c_str(), KindName(t.kind), t.samples.size(), t.anchors.a.x(),
          t.anchors.a.y(), t.anchors.a.z(), t.anchors.g.x(), t.anchors.g.y(), t.anchors.g.z(),
          Count(t.schedule.size(), "contact event").c_str());
    }
    if (!o->plot.empty()) {
      grounding::WriteTargetsPlot(o->plot, targets, scene);
      std::printf("  plot %s\n", o->plot.c_str());
    }
  });
}

void AddPlan(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "plan",
      "Solve grounded targets into timed whole-body plans (base, arms, grippers), invocation after "
      "invocation from the robot's start (exit 1, no plan written, when one cannot be planned: "
      "unreachable, in collision or not converged; the plots are still written)");
  struct Options {
    std::string targets, scene, robot, robot_state, out, plots, only;
  };
  auto o = std::make_shared<Options>();
  o->robot = core::AssetPath("robots/ranger_nero.xml").string();
  cmd->add_option("--targets", o->targets, "Targets (*.targets.json, from saki ground)")
      ->required();
  cmd->add_option("--scene", o->scene,
                  "Scene the targets were grounded in (*.scene.json): its entities are the "
                  "obstacles the robot keeps clear of")
      ->required();
  cmd->add_option("--robot", o->robot, "Robot MJCF file")->capture_default_str();
  cmd->add_option("--robot-state", o->robot_state,
                  "Where the robot starts (*.robot-state.json; default home at the origin)");
  cmd->add_option("--invocation", o->only,
                  "Plan only this invocation (by id), from the robot's start state");
  cmd->add_option("-o,--output", o->out, "Plan to write (*.plan.json)")->required();
  cmd->add_option("--plots", o->plots,
                  "Also write SVG plots into this folder (base path, TCP against targets, joints "
                  "against limits)");
  cmd->callback([o] {
    const robot::Model model = robot::Model::LoadMjcf(o->robot);
    const grounding::Targets targets = grounding::LoadTargets(o->targets);
    const scene::Scene scene = scene::LoadScene(o->scene);
    Eigen::VectorXd z = model.HomeConfiguration();
    if (!o->robot_state.empty()) {
      const robot::RobotStart start = robot::LoadRobotStart(o->robot_state);
      if (start.configuration) {
        if (start.configuration->size() != model.nz()) {
          throw Error(o->robot_state + ": /configuration has " +
                      std::to_string(start.configuration->size()) + " entries, the robot (" +
                      o->robot + ") has " + std::to_string(model.nz()));
        }
        z = *start.configuration;
        if ((z.array() < model.lower().array()).any() ||
            (z.array() > model.upper().array()).any()) {
          throw Error(o->robot_state + ": /configuration is outside the robot's joint limits");
        }
      } else {
        z = model.HomeConfiguration(start.base());
      }
    }
    std::vector<wholebody::InvocationPlan> plans;
    std::vector<const grounding::InvocationTargets*> planned;
    wholebody::PlanFile file;
    file.robot = o->robot;
    file.joint_names.assign(model.config_names().begin() + 3, model.config_names().end());
    bool failed = false;
    double clock = 0;
    for (const grounding::InvocationTargets& t : targets.invocations) {
      if (!o->only.empty() && t.invocation != o->only) continue;
      wholebody::InvocationPlan p = wholebody::Solve(model, t, scene, z);
      const wholebody::Summary& s = p.summary;
      // A slower pace than the demonstration's (SolveOptions::slower_time_scales) is reported.
      // So is a plan that the rescue's raised clearance made (SolveOptions::clearance_rounds).
      char pace[96] = "";
      int used = 0;
      if (s.time_scale != 1) {
        used = std::snprintf(pace, sizeof pace, "at %.2gx the pace  ", s.time_scale);
      }
      if (s.clearance_rounds > 0) {
        std::snprintf(pace + used, sizeof pace - static_cast<std::size_t>(used),
                      "clearance raised %d times  ", s.clearance_rounds);
      }
      std::printf(
          "  %-20s %-13s %3d iterations  %6.1f ms  duration %6.2f s  position %.1e m  angle "
          "%.1e rad  %s%s\n",
          t.invocation.c_str(), wholebody::StatusName(s.status), s.iterations, 1e3 * s.seconds,
          p.plan.duration(), s.max_position_error, s.max_angle_error, pace,
          s.status == wholebody::Status::kOk ? "" : s.message.c_str());
      file.invocations.push_back(wholebody::ToPlanned(model, p, t, clock));
      clock += p.plan.duration();
      z = p.z.back();
      failed |= s.status != wholebody::Status::kOk;
      plans.push_back(std::move(p));
      planned.push_back(&t);
      if (failed) break;  // the next invocation would start from a plan that cannot run
    }
    if (!o->only.empty() && plans.empty()) {
      throw Error(o->targets + ": no invocation \"" + o->only + "\"");
    }
    if (!o->plots.empty()) {
      wholebody::WritePlanPlots(o->plots, model, plans, planned, scene);
      std::printf("  plots in %s\n", o->plots.c_str());
    }
    if (failed) {
      const wholebody::InvocationPlan& bad = plans.back();
      throw Error(o->targets + ": invocation " + planned.back()->invocation +
                  " cannot be planned (" + wholebody::StatusName(bad.summary.status) +
                  "): " + bad.summary.message + "; nothing written to " + o->out);
    }
    wholebody::SavePlanFile(o->out, file);
    std::printf("%s: %s, %.2f s\n", o->out.c_str(), Count(plans.size(), "invocation").c_str(),
                clock);
  });
}

}  // namespace

void AddPlanCommands(CLI::App& app) {
  AddAssemble(app);
  AddGround(app);
  AddPlan(app);
}

}  // namespace saki::cli

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include "cli/commands.h"
#include "core/assets.h"
#include "eval/statistics.h"
#include "eval/trial.h"
#include "execution/log_plot.h"
#include "sim/task_world.h"

namespace saki::cli {
namespace {

struct TrialFlags {
  std::string world = "s4";
  std::uint64_t seed = 0;
  bool no_visual_updates = false;
  std::string reference = "prepared";
  std::string out;
  std::string skills, objects;
};

void AddTrialFlags(CLI::App* cmd, TrialFlags* f, const char* world_flag) {
  f->skills = core::AssetPath("skills").string();
  f->objects = core::AssetPath("objects").string();
  cmd->add_option(world_flag, f->world, "Task world")
      ->check(CLI::IsMember(sim::TaskNames()))
      ->capture_default_str();
  cmd->add_option("--seed", f->seed, "Layout and sensor-noise seed (of the first trial)")
      ->capture_default_str();
  cmd->add_flag("--no-visual-updates", f->no_visual_updates,
                "Never revise a plan after it started (the ablation)");
  cmd->add_option("--reference", f->reference,
                  "How object targets are made: prepared (SAKI), direct (the raw reconstructed "
                  "track, endpoint-corrected) or ditto (the raw track moved rigidly)")
      ->check(CLI::IsMember({"prepared", "direct", "ditto"}))
      ->capture_default_str();
  cmd->add_option("--skills", f->skills, "Folder of prepared skills")->capture_default_str();
  cmd->add_option("--objects", f->objects, "Folder of object models")->capture_default_str();
}

void PrintLatency(std::vector<double> ms) {
  if (ms.empty()) return;
  std::sort(ms.begin(), ms.end());
  const int n = static_cast<int>(ms.size());
  std::printf(", replan median %.2f ms, p99 %.2f ms", eval::Quantile(ms.data(), n, 0.5),
              eval::Quantile(ms.data(), n, 0.99));
}

}  // namespace

void AddRunCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "run",
      "Run one closed-loop trial in a seeded task world: scan, assemble, plan, execute with visual "
      "updates; prints `outcome: success` or `outcome: failure (<cause>)` (exit 0 when the trial "
      "ran, whatever its outcome; 1 on an error) and writes the run log");
  struct Options : TrialFlags {
    std::string render;
    double render_every = 0;
    bool truth = false;
    std::string plans;
  };
  auto o = std::make_shared<Options>();
  AddTrialFlags(cmd, o.get(), "--world");
  cmd->add_option("-o,--out", o->out, "Output folder (default out/run/<world>_<seed>)");
  cmd->add_option("--render", o->render,
                  "Folder for key-frame PNGs (overview and head camera at each key moment) and "
                  "their strip, keyframes.png");
  cmd->add_option("--render-every", o->render_every,
                  "With --render: also a key frame every this many seconds of robot time")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--truth", o->truth,
                "Also write OUT/truth.jsonl: the simulator's poses of the free objects and the "
                "grippers' openings and TCP poses every 0.1 s (for analysis; the executive never "
                "sees it)");
  cmd->add_option("--plans", o->plans,
                  "Folder for every plan the executive sends (plan_<id>.plan.json, the run log's "
                  "plan id) with the targets, scene estimate and start it was solved from (the "
                  "inputs of saki plan) and its plots");
  cmd->callback([o] {
    eval::TrialOptions t;
    t.world = o->world;
    t.seed = o->seed;
    t.visual_updates = !o->no_visual_updates;
    t.reference = grounding::ParseReferenceMode(o->reference);
    t.out = o->out.empty()
                ? std::filesystem::path("out/run") / (o->world + "_" + std::to_string(o->seed))
                : std::filesystem::path(o->out);
    t.skills = o->skills;
    t.objects = o->objects;
    t.render = o->render;
    t.render_every = o->render_every;
    t.print_key_frames = true;
    if (o->truth) t.truth_trace = t.out / "truth.jsonl";
    t.plans = o->plans;
    const eval::TrialResult r = eval::RunTrial(t);
    if (!r.check.empty()) std::printf("check: %s\n", r.check.c_str());
    std::printf(
        "run: %d invocation(s) completed, %.1f s of robot time, %.1f s wall, initial solve "
        "%.1f ms, %d replan(s) (%d failed)",
        r.run.invocations_completed, r.run.robot_time, r.wall_seconds, r.run.initial_solve_ms,
        r.run.replans, r.run.replans_failed);
    PrintLatency(r.run.replan_ms);
    const sim::TrackingStats& tr = r.tracking;
    std::printf(
        "\ntracking: base max %.3f m (RMS %.3f), yaw max %.3f rad, joints max %.3f rad "
        "(RMS %.3f; %s at %.2f s)\n",
        tr.max_base_position, tr.rms_base_position, tr.max_base_yaw, tr.max_joint, tr.rms_joint,
        r.worst_joint.empty() ? "-" : r.worst_joint.c_str(), tr.max_joint_time);
    std::printf("log: %s (%ld records)\n", r.log.c_str(), r.log_records);
    if (!t.truth_trace.empty()) std::printf("truth: %s\n", t.truth_trace.c_str());
    if (r.success) {
      std::printf("outcome: success\n");
    } else {
      std::printf("outcome: failure (%s)\n", r.cause.c_str());
    }
  });
}

void AddLogCommand(CLI::App& app) {
  CLI::App* log = app.add_subcommand("log", "Inspect run logs");
  log->require_subcommand(1);
  CLI::App* plot = log->add_subcommand(
      "plot",
      "Draw a run log: visual_update.svg (estimates, final object targets of the promoted plans, "
      "replan latency) and paths.svg (base and TCP paths, entity estimates)");
  struct Options {
    std::string log, out;
  };
  auto o = std::make_shared<Options>();
  plot->add_option("LOG", o->log, "A run.log.jsonl")->required()->check(CLI::ExistingFile);
  plot->add_option("-o,--out", o->out, "Output folder")->required();
  plot->callback([o] {
    for (const auto& f : execution::PlotRunLog(o->log, o->out)) {
      std::printf("wrote %s\n", f.c_str());
    }
  });
}

void AddEvalCommand(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Run seeded closed-loop trials of a suite and report the success rate: every initiated "
      "trial counts (planning failures, timeouts and crashes are failures); ends with "
      "`RESULT <suite> <condition> n/N (pct%) [lo, hi]` (Wilson 95 %) and the failure causes");
  struct Options : TrialFlags {
    int trials = 15;
  };
  auto o = std::make_shared<Options>();
  AddTrialFlags(cmd, o.get(), "--suite");
  cmd->add_option("--trials", o->trials, "Number of trials (seeds seed … seed + trials − 1)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("-o,--out", o->out, "Output folder (default out/eval/<suite>)");
  cmd->callback([o] {
    const std::string condition = o->reference + (o->no_visual_updates ? "_no_visual_updates" : "");
    const std::filesystem::path dir = o->out.empty() ? std::filesystem::path("out/eval") / o->world
                                                     : std::filesystem::path(o->out);
    int successes = 0;
    std::map<std::string, int> causes;
    std::map<std::string, std::pair<int, int>> stages;  // held at the end / trials
    std::vector<double> replan_ms, wall;
    for (int i = 0; i < o->trials; ++i) {
      eval::TrialOptions t;
      t.world = o->world;
      t.seed = o->seed + static_cast<std::uint64_t>(i);
      t.visual_updates = !o->no_visual_updates;
      t.reference = grounding::ParseReferenceMode(o->reference);
      t.out = dir / (condition + "_seed" + std::to_string(t.seed));
      t.skills = o->skills;
      t.objects = o->objects;
      eval::TrialResult r;
      try {
        r = eval::RunTrial(t);
      } catch (const std::exception& e) {  // a crashed trial is a failed trial
        r.success = false;
        r.cause = std::string("crash: ") + e.what();
        r.cause_class = "crash";
      }
      successes += r.success;
      if (!r.success) ++causes[r.cause_class];
      for (const auto& [stage, ok] : r.stages) {
        auto& [n, total] = stages[stage];
        n += ok;
        ++total;
      }
      replan_ms.insert(replan_ms.end(), r.run.replan_ms.begin(), r.run.replan_ms.end());
      wall.push_back(r.wall_seconds);
      std::printf("trial %d seed %llu: %s%s (%.1f s wall, %d replans)\n", i + 1,
                  static_cast<unsigned long long>(t.seed),
                  r.success ? "success" : "failure: ", r.cause.c_str(), r.wall_seconds,
                  r.run.replans);
      std::fflush(stdout);
    }
    std::sort(wall.begin(), wall.end());
    std::printf("wall time per trial: median %.1f s", eval::Quantile(wall.data(), o->trials, 0.5));
    std::sort(replan_ms.begin(), replan_ms.end());
    std::printf("; %zu replans", replan_ms.size());
    PrintLatency(replan_ms);
    std::printf("\n");
    for (const auto& [cause, count] : causes) std::printf("cause %s: %d\n", cause.c_str(), count);
    if (stages.size() > 1) {
      for (const auto& [stage, counts] : stages) {
        std::printf("stage %s: %d/%d\n", stage.c_str(), counts.first, counts.second);
      }
    }
    const eval::Interval ci = eval::Wilson(successes, o->trials);
    std::printf("RESULT %s %s %d/%d (%.0f%%) [%.2f, %.2f]\n", o->world.c_str(), condition.c_str(),
                successes, o->trials, 100.0 * successes / o->trials, ci.lo, ci.hi);
  });
}

}  // namespace saki::cli

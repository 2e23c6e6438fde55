#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "execution/executive.h"
#include "sim/mujoco_backend.h"

namespace saki::eval {

/// One closed-loop trial's settings.
struct TrialOptions {
  std::string world = "s4";
  std::uint64_t seed = 0;
  bool visual_updates = true;
  grounding::ReferenceMode reference = grounding::ReferenceMode::kPrepared;
  std::filesystem::path out;      ///< folder for world/, run.log.jsonl (and key frames)
  std::filesystem::path skills;   ///< default: the bundled skills
  std::filesystem::path objects;  ///< default: the bundled object models
  std::filesystem::path render;   ///< key frames here when not empty
  double render_every = 0;        ///< [s] extra key frames while executing
  bool print_key_frames = false;  ///< say each key frame on stdout
  /// When set, the simulator's true poses of the free objects (and the robot's configuration,
  /// the grippers' openings and TCP poses) are written here every 0.1 s as JSON lines, for
  /// analysing a failure against the run log. The harness writes it; nothing of it reaches the
  /// executive.
  std::filesystem::path truth_trace;
  /// When set, every plan the executive sends is written here as plan_<id>.plan.json (its id
  /// in the run log's "promotion" records) beside the targets, scene estimate and start it was
  /// solved from (plan_<id>.targets.json, .scene.json, .robot-state.json: the inputs of `saki
  /// plan`) and its plots (plan_<id>_plots/).
  std::filesystem::path plans;
};

/// How a trial went: the executive's result, the world's verdict, and the cause of a failure.
struct TrialResult {
  bool success = false;
  std::string cause;  ///< empty on success: "planning failure: …", "drop: …", "missed target: …"
  std::string cause_class;  ///< the cause's first word(s): "planning failure", "drop", "timeout", …
  std::string check;        ///< what the world's check measured (after every trial)
  /// The world's stages (l1_ab: can_in_bin, tape_in_basket) and whether each holds at the end,
  /// read even when the trial failed (a failed second stage still shows a done first one).
  std::vector<std::pair<std::string, bool>> stages;
  execution::RunResult run;
  sim::TrackingStats tracking;
  std::string worst_joint;  ///< the configuration entry of tracking.max_joint ("" if none)
  double wall_seconds = 0;
  std::filesystem::path log;
  long log_records = 0;
};

/// Runs one trial end to end: the seeded task world, the simulated robot and camera, the
/// executive on the world's goal, then — when every invocation completed — waits up to 5 s for
/// the objects to rest and reads the world's success check. Throws saki::Error only on bad
/// input (unknown world, unreadable skills); everything that goes wrong in the trial is its
/// outcome.
TrialResult RunTrial(const TrialOptions& options);

/// The class of a failure cause: the text before its first ':' or '(' ("drop: the gripper …" →
/// "drop").
std::string CauseClass(const std::string& cause);

}  // namespace saki::eval

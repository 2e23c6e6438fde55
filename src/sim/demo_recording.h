#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

/// Synthetic human demonstrations recorded by a simulated stereo camera (`saki record-demo`):
/// the scripted motion of skill::GenerateDemoMotion rendered in a MuJoCo scene, with a
/// hand-and-forearm proxy that reaches, grasps and carries the object (occluding part of it) and
/// lets go, seen by a calibrated, rectified stereo pair. Writes the demonstration folder that
/// `saki recover` reads (perception/demonstration.h) and, apart from it, the ground truth.
namespace saki::sim {

struct RecordOptions {
  int width = 640, height = 480;  ///< [px]
  double rate = 30;               ///< [Hz] frame rate
  double fovy_deg = 55;           ///< vertical field of view
  double baseline = 0.12;         ///< [m] (a ZED-class head camera)
  bool moving_camera = true;      ///< the camera sways a few cm (a handheld or head camera)
  double pixel_noise = 2.0;       ///< σ of the image noise, in 8-bit levels
  double mask_drop_rate = 0.03;   ///< fraction of frames whose mask file is missing
  /// Also write disparity/NNNNNN.pfm: the left camera's exact disparity from the renderer's depth
  /// (f·baseline/z; +inf where nothing was hit). Recovery then imports it instead of running
  /// stereo: what is left of its error is the recovery's own, not the stereo's.
  bool true_disparity = false;
};

struct RecordSummary {
  int frames = 0;
  std::vector<std::string> mask_ids;  ///< the object first, then the static entities
  int dropped_masks = 0;              ///< over all ids
  std::string object_id;
  double seconds = 0;  ///< wall time
};

/// Records `task` (can_disposal, tape_placement, wiping, pouring) with `seed` into `dir`:
///   calibration.json, camera_poses.jsonl, frames/NNNNNN_{left,right}.png,
///   masks/<id>/NNNNNN.png for the object and each entity (mask noise: per frame the boundary
///   shrinks or grows by 1–2 px at random, and a fraction of frames has no mask file),
///   hand_masks/NNNNNN.png (exact), disparity/NNNNNN.pfm (with RecordOptions::true_disparity),
///   scene.xml (the MuJoCo scene, loadable on its own), and
///   ground_truth.track.json — the true object motion at the frame times (never read by
///   recovery). Same task, seed and options, same files. Throws saki::Error for an unknown task
///   or invalid options.
RecordSummary RecordDemo(const std::string& task, std::uint64_t seed,
                         const std::filesystem::path& dir, const RecordOptions& options = {});

/// Renders `pairs` stereo views of a chessboard (columns × rows inner corners, `square` metres)
/// at seeded poses 0.5–1.1 m in front of the same stereo pair as RecordDemo (size, field of view,
/// baseline from `options`), for `saki calibrate`: `dir/left_NN.png`, `dir/right_NN.png`, and the
/// camera's true rectified calibration in `dir/true_calibration.json` (MuJoCo's cameras are
/// ideal pinholes). Returns the number of pairs written.
int RecordCalibrationPairs(const std::filesystem::path& dir, std::uint64_t seed, int columns,
                           int rows, double square, int pairs, const RecordOptions& options = {});

}  // namespace saki::sim

// Perception commands: record a synthetic stereo demonstration, recover an object track from a
// demonstration folder, compute one pair's disparity.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <numbers>

#include "cli/commands.h"
#include "core/assets.h"
#include "core/error.h"
#include "core/format.h"
#include "core/svg.h"
#include "perception/calibration.h"
#include "perception/demonstration.h"
#include "perception/recover.h"
#include "perception/stereo.h"
#include "perception/track.h"
#include "sim/demo_recording.h"
#include "skill/demo_track.h"
#include "skill/object_model.h"

namespace saki::cli {
namespace {

namespace fs = std::filesystem;

void AddRecordDemo(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "record-demo",
      "Render a synthetic human demonstration (hand proxy, stereo pair, masks) into a "
      "demonstration folder, with its ground-truth track beside it");
  struct Options {
    std::string task, out;
    std::uint64_t seed = 0;
    sim::RecordOptions record;
    bool still = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--task", o->task, "Task")->required()->check(CLI::IsMember(skill::DemoTasks()));
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("-o,--output", o->out, "Demonstration folder to write")->required();
  cmd->add_option("--width", o->record.width, "Image width [px]")->capture_default_str();
  cmd->add_option("--height", o->record.height, "Image height [px]")->capture_default_str();
  cmd->add_option("--rate", o->record.rate, "Frame rate [Hz]")->capture_default_str();
  cmd->add_option("--baseline", o->record.baseline, "Stereo baseline [m]")->capture_default_str();
  cmd->add_option("--mask-drop-rate", o->record.mask_drop_rate,
                  "Fraction of frames without a mask file")
      ->capture_default_str();
  cmd->add_flag("--still-camera", o->still, "Keep the camera still (default: it sways a few cm)");
  cmd->add_flag("--true-disparity", o->record.true_disparity,
                "Also write disparity/ (the left camera's exact disparity, from the renderer's "
                "depth): recovery imports it instead of running stereo");
  cmd->callback([o] {
    o->record.moving_camera = !o->still;
    const sim::RecordSummary s = sim::RecordDemo(o->task, o->seed, o->out, o->record);
    std::string ids;
    for (const std::string& id : s.mask_ids) ids += (ids.empty() ? "" : ", ") + id;
    std::printf(
        "wrote %s: %d frames %dx%d at %g Hz, masks of %s (%d dropped), ground truth in "
        "ground_truth.track.json (%.1f s)\n",
        o->out.c_str(), s.frames, o->record.width, o->record.height, o->record.rate, ids.c_str(),
        s.dropped_masks, s.seconds);
  });
}

perception::ObjectShape ShapeOfClass(const std::string& cls, const std::string& objects_dir) {
  const fs::path file =
      fs::path(objects_dir.empty() ? core::AssetPath("objects").string() : objects_dir) /
      (cls + ".object.json");
  SAKI_THROW_UNLESS(fs::exists(file), "no object model for class \"" + cls + "\" (" +
                                          file.string() + " is missing; --objects DIR or --class)");
  const skill::ObjectModel model = skill::LoadObjectModel(file);
  perception::ObjectShape shape;
  if (model.shape == skill::ShapeKind::kCylinder) {
    shape.kind = perception::ObjectShape::Kind::kCylinder;
    shape.size = Eigen::Vector3d(model.size[0], model.size[1], 0);
    if (model.hollow) {
      shape.inner_radius = model.hollow->inner_radius;
      shape.bottom_thickness = model.hollow->bottom_thickness;
    }
  } else if (model.shape == skill::ShapeKind::kBox) {
    shape.kind = perception::ObjectShape::Kind::kBox;
    shape.size = model.size.head<3>();
    if (!model.contacts.empty()) {
      shape.contact_normal = model.contacts.front().X_OC.rotation().matrix().col(2);
    }
  } else {
    throw Error(file.string() +
                ": recovery fits cylinders and boxes; this model's shape is "
                "neither");
  }
  return shape;
}

void WriteRecoveryPlots(const fs::path& dir, const perception::Recovery& r,
                        const perception::ObjectTrack* truth) {
  fs::create_directories(dir);
  const char* axes[] = {"x", "y", "z"};
  const char* colours[] = {"#1f77b4", "#2ca02c", "#d62728"};
  std::vector<core::PlotPanel> panels;
  for (int a = 0; a < 3; ++a) {
    core::PlotPanel p;
    p.title = std::string("object position ") + axes[a];
    p.x_label = "t [s]";
    p.y_label = "[m]";
    core::PlotSeries measured, inferred, gt;
    measured.label = "recovered (measured)";
    measured.points = true;
    measured.color = colours[a];
    inferred.label = "bridged (inferred)";
    inferred.points = true;
    inferred.color = "#ff7f0e";
    for (const perception::TrackFrame& f : r.track.frames) {
      auto& s = f.measured ? measured : inferred;
      s.x.push_back(f.t);
      s.y.push_back(f.position[a]);
    }
    if (truth) {
      gt.label = "ground truth";
      gt.color = "#555555";
      gt.dashed = true;
      for (const perception::TrackFrame& f : truth->frames) {
        gt.x.push_back(f.t);
        gt.y.push_back(f.position[a]);
      }
      p.series.push_back(gt);
    }
    p.series.push_back(measured);
    if (!inferred.x.empty()) p.series.push_back(inferred);
    if (r.transport) {
      p.markers = {r.transport->first, r.transport->second};
      p.marker_labels = {"transport", "release"};
    }
    panels.push_back(p);
  }
  core::PlotPanel pts;
  pts.title = "points per frame (after hand and outlier removal)";
  pts.x_label = "t [s]";
  pts.y_label = "points";
  core::PlotSeries n;
  n.points = true;
  for (const perception::FrameReport& f : r.frames) {
    n.x.push_back(f.t);
    n.y.push_back(f.points);
  }
  pts.series.push_back(n);
  panels.push_back(pts);
  core::WriteSvg(dir / "recovery.svg", panels);
  std::printf("wrote %s\n", (dir / "recovery.svg").c_str());
  std::FILE* csv = std::fopen((dir / "frames.csv").c_str(), "w");
  SAKI_THROW_UNLESS(csv, (dir / "frames.csv").string() + ": cannot write");
  std::fprintf(csv, "frame,t,mask_pixels,points,fit_rms_mm,measured,why_not\n");
  for (const perception::FrameReport& f : r.frames) {
    std::fprintf(csv, "%d,%.4f,%d,%d,%.2f,%d,\"%s\"\n", f.frame, f.t, f.mask_pixels, f.points,
                 1e3 * f.fit_rms, f.measured ? 1 : 0, f.why_not.c_str());
  }
  std::fclose(csv);
  std::printf("wrote %s\n", (dir / "frames.csv").c_str());
}

void AddRecover(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "recover",
      "Recover an object's track from a stereo demonstration folder (docs/perception.md)");
  struct Options {
    std::string dir, object, out, plots, cls, objects, truth;
    std::vector<std::string> entities;
    std::vector<std::string> solid_classes = perception::RecoverOptions{}.solid_classes;
    perception::StereoOptions stereo;
    bool built_in = false;
    double depth_step = perception::RecoverOptions{}.depth_step;
    bool no_resting = false;
    bool no_backward = false;
    bool no_turned = false;
    bool no_level = false;
    double backward_memory_mb = perception::RecoverOptions{}.backward_pass_memory_mb;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("DIR", o->dir, "Demonstration folder")->required();
  cmd->add_option("--object", o->object, "Object id (its masks are masks/<id>/)")->required();
  cmd->add_option("-o,--output", o->out, "Track file to write (*.track.json)")->required();
  cmd->add_option("--plots", o->plots, "Folder for recovery plots (SVG)");
  cmd->add_option("--class", o->cls, "Object class (default: the id without _<n>)");
  cmd->add_option("--objects", o->objects, "Folder of object models (default: the bundled ones)");
  cmd->add_option("--entities", o->entities,
                  "Entity ids to register (default: every other masks/ folder)");
  cmd->add_option("--solid-classes", o->solid_classes,
                  "Entity classes the object cannot sink into (a table it lies on); none: \"\"")
      ->capture_default_str();
  cmd->add_option("--truth", o->truth, "A ground-truth track to compare against (prints errors)");
  cmd->add_option("--num-disparities", o->stereo.num_disparities, "Stereo search range [px]")
      ->capture_default_str();
  cmd->add_option("--block-size", o->stereo.block_size, "Stereo block size [px]")
      ->capture_default_str();
  cmd->add_flag("--built-in-stereo", o->built_in,
                "Use the built-in stereo even when the folder has disparity/");
  cmd->add_option("--depth-step", o->depth_step,
                  "Disparity step [px] taken as a depth discontinuity: no points near it; 0: off")
      ->capture_default_str();
  cmd->add_flag("--no-resting", o->no_resting,
                "Fit every frame on its own (no pooled pose while the object rests)");
  cmd->add_flag("--no-backward-pass", o->no_backward,
                "Fit the frames forward only (no second pass from the last frame back)");
  cmd->add_option("--backward-memory", o->backward_memory_mb,
                  "[MB] Most the backward pass keeps of the frames before it runs over them")
      ->capture_default_str();
  cmd->add_flag("--no-turned-starts", o->no_turned,
                "No fits from turned starts where the rotation prior holds a fit back");
  cmd->add_flag(
      "--no-level", o->no_level,
      "Leave the fits of an object standing on a table (a solid's top) as tilted as fitted");
  cmd->callback([o] {
    const perception::Demonstration demo = perception::OpenDemonstration(o->dir);
    perception::RecoverOptions options;
    options.object_id = o->object;
    options.object_class = o->cls.empty() ? perception::ClassOfId(o->object) : o->cls;
    options.shape = ShapeOfClass(options.object_class, o->objects);
    options.stereo = o->stereo;
    options.entity_ids = o->entities;
    options.solid_classes.clear();
    for (const std::string& c : o->solid_classes) {
      if (!c.empty()) options.solid_classes.push_back(c);
    }
    options.use_imported_disparity = !o->built_in;
    options.depth_step = o->depth_step;
    options.resting_contact = !o->no_resting;
    options.backward_pass = !o->no_backward;
    options.backward_pass_memory_mb = o->backward_memory_mb;
    options.turned_starts = !o->no_turned;
    options.level_on_supports = !o->no_level;
    const perception::Recovery r = perception::Recover(demo, options);
    perception::SaveTrack(o->out, r.track);
    int measured = 0;
    for (const perception::TrackFrame& f : r.track.frames) measured += f.measured ? 1 : 0;
    const double total = r.read_seconds + r.depth_seconds + r.fit_seconds;
    std::printf("wrote %s: %zu frames (%d measured, %zu bridged) from %zu, %zu entities\n",
                o->out.c_str(), r.track.frames.size(), measured, r.track.frames.size() - measured,
                demo.frames.size(), r.track.entities.size());
    for (const perception::TrackEntity& e : r.track.entities) {
      const Eigen::Vector3d p = e.pose.translation();
      std::printf("  entity %-10s %-7s at (%.3f, %.3f, %.3f) m, size %.3f x %.3f x %.3f m\n",
                  e.id.c_str(), e.class_name.c_str(), p.x(), p.y(), p.z(), e.size.x(), e.size.y(),
                  e.size.z());
    }
    for (const perception::RestingSpan& rest : r.resting) {
      std::printf("  at rest %.2f-%.2f s (%d frames pooled)%s\n", rest.begin, rest.end, rest.frames,
                  rest.support.empty() ? "" : (", on " + rest.support).c_str());
      if (rest.set_down.stay > 0) {
        const Eigen::Vector3d mm = -1000 * rest.set_down.offset;  // what the held fits read
        std::printf(
            "  set down there: %d frames held there set onto the rest (they read (%.1f, "
            "%.1f, %.1f) mm off), %d arriving shifted\n",
            rest.set_down.stay, mm.x(), mm.y(), mm.z(), rest.set_down.shifted);
      }
    }
    if (r.hold) {
      const Eigen::Vector3d& d = r.hold->direction;
      std::printf(
          "  held: the hand toward (%.2f, %.2f, %.2f) in the object's frame (from %d touches "
          "as it was picked up); it weighed the fits of %d frames and changed %d\n",
          d.x(), d.y(), d.z(), r.hold->reference_frames, r.hold->frames_checked,
          r.hold->frames_changed);
    }
    if (r.backward.frames_fitted > 0) {
      std::printf(
          "  backward pass: %d frames fitted from the frame after them, %d fits new, %d of those "
          "chosen%s\n",
          r.backward.frames_fitted, r.backward.added, r.backward.chosen,
          r.backward.pieces > 1
              ? core::Format(" (in %d pieces: --backward-memory)", r.backward.pieces).c_str()
              : "");
    }
    if (r.turned.frames_strained > 0) {
      std::printf(
          "  turned starts: %d frames held back by the rotation prior fitted again, %d fits new, "
          "%d of those chosen\n",
          r.turned.frames_strained, r.turned.added, r.turned.chosen);
    }
    if (r.pressed.flush > 0) {
      std::printf(
          "  pressed on a plate: %d frames turned flush, %d of them onto the contact face (and %d "
          "frames beside them by the same turn)\n",
          r.pressed.flush, r.pressed.contact_turned, r.pressed.carried);
    }
    if (r.levelled.frames > 0) {
      std::printf(
          "  standing on a support: %d frames within 1 cm of a solid's top turned level (by "
          "%.1f deg, median; at most %.1f)\n",
          r.levelled.frames, r.levelled.median_turn * 180 / std::numbers::pi,
          r.levelled.max_turn * 180 / std::numbers::pi);
    }
    if (r.transport) {
      std::printf("  rigid transport %.2f-%.2f s\n", r.transport->first, r.transport->second);
    }
    std::printf(
        "  reading images %.2f s, depth %s %.2f s, recovery %.2f s: %.1f frames/s (%.1f "
        "without reading)\n",
        r.read_seconds, demo.has_disparity && !o->built_in ? "(imported)" : "(SGBM)",
        r.depth_seconds, r.fit_seconds, total > 0 ? double(demo.frames.size()) / total : 0.0,
        r.depth_seconds + r.fit_seconds > 0
            ? double(demo.frames.size()) / (r.depth_seconds + r.fit_seconds)
            : 0.0);
    std::optional<perception::ObjectTrack> truth;
    if (!o->truth.empty()) {
      truth = perception::LoadTrack(o->truth);
      const perception::TrackErrors e = perception::CompareTracks(
          r.track, *truth, options.shape.kind == perception::ObjectShape::Kind::kBox);
      std::printf(
          "  against %s: %d frames, position RMSE %.1f mm (max %.1f), axis RMSE %.2f deg, "
          "orientation RMSE %.2f deg, %d observability mismatches\n",
          o->truth.c_str(), e.frames, 1e3 * e.position_rmse, 1e3 * e.position_max, e.axis_rmse_deg,
          e.orientation_rmse_deg, e.observability_mismatches);
    }
    if (!o->plots.empty()) WriteRecoveryPlots(o->plots, r, truth ? &*truth : nullptr);
  });
}

void AddStereo(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "stereo", "Disparity of one rectified pair (OpenCV SGBM), written as PFM (+inf invalid)");
  struct Options {
    std::string left, right, out;
    perception::StereoOptions stereo;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("LEFT", o->left, "Left image")->required()->check(CLI::ExistingFile);
  cmd->add_option("RIGHT", o->right, "Right image")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->out, "PFM file to write")->required();
  cmd->add_option("--num-disparities", o->stereo.num_disparities,
                  "Search range [px], a multiple of 16")
      ->capture_default_str();
  cmd->add_option("--min-disparity", o->stereo.min_disparity, "Smallest disparity [px]")
      ->capture_default_str();
  cmd->add_option("--block-size", o->stereo.block_size, "Block size [px], odd")
      ->capture_default_str();
  cmd->callback([o] {
    const perception::DisparityMap d = perception::ComputeDisparity(o->left, o->right, o->stereo);
    perception::WritePfm(o->out, d);
    std::size_t valid = 0;
    for (float v : d.data) valid += perception::DisparityMap::Valid(v) ? 1 : 0;
    std::printf("wrote %s: %dx%d, %.1f %% of pixels valid\n", o->out.c_str(), d.width, d.height,
                100.0 * double(valid) / double(d.data.size()));
  });
}

// "9x6" → (9, 6); throws a usage-style saki::Error otherwise.
std::pair<int, int> ParseBoard(const std::string& text) {
  int c = 0, r = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &c, &x, &r, &extra) != 3 || (x != 'x' && x != 'X') ||
      c < 2 || r < 2) {
    throw Error("--board: expected COLSxROWS inner corners, e.g. 9x6 (found \"" + text + "\")");
  }
  return {c, r};
}

void AddCalibrate(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "calibrate",
      "Stereo calibration and rectification from chessboard image pairs (OpenCV calib3d)");
  struct Options {
    std::string left, right, board, out;
    double square = 0;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--left", o->left, "Left images: a file pattern, quoted (e.g. 'L*.png')")
      ->required();
  cmd->add_option("--right", o->right, "Right images: a pattern; paired with --left in order")
      ->required();
  cmd->add_option("--board", o->board, "Inner corners COLSxROWS, e.g. 9x6")->required();
  cmd->add_option("--square", o->square, "Square size [m]")->required();
  cmd->add_option("-o,--output", o->out, "calibration.json to write")->required();
  cmd->callback([o] {
    const auto [columns, rows] = ParseBoard(o->board);
    const auto left = perception::MatchFiles(o->left), right = perception::MatchFiles(o->right);
    const perception::StereoCalibrationResult r =
        perception::CalibrateStereo(left, right, {columns, rows, o->square});
    perception::SaveStereoCalibration(o->out, r.calibration);
    for (const std::string& why : r.skipped) std::printf("skipped %s\n", why.c_str());
    const perception::StereoCalibration& c = r.calibration;
    std::printf(
        "wrote %s: %zu of %zu pairs used, RMS reprojection error %.3f px; rectified %dx%d, "
        "fx %.2f fy %.2f cx %.2f cy %.2f px, baseline %.4f m\n",
        o->out.c_str(), r.used.size(), left.size(), r.rms, c.width, c.height, c.fx, c.fy, c.cx,
        c.cy, c.baseline);
  });
}

void AddRectify(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "rectify", "Map raw stereo frames into the rectified images a calibration describes");
  struct Options {
    std::string calibration, left, right, out;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("CALIBRATION", o->calibration, "calibration.json from saki calibrate")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--left", o->left, "Raw left frames: a pattern, quoted")->required();
  cmd->add_option("--right", o->right, "Raw right frames: a pattern, paired in order")->required();
  cmd->add_option("-o,--output", o->out, "Folder: writes NNNNNN_left.png and NNNNNN_right.png")
      ->required();
  cmd->callback([o] {
    const perception::StereoCalibration c = perception::LoadStereoCalibration(o->calibration);
    const auto left = perception::MatchFiles(o->left), right = perception::MatchFiles(o->right);
    SAKI_THROW_UNLESS(
        left.size() == right.size(),
        core::Format("rectify: %zu left frames but %zu right frames", left.size(), right.size()));
    for (std::size_t i = 0; i < left.size(); ++i) {
      const std::string stem = perception::FrameStem(static_cast<int>(i));
      perception::RectifyPair(c, left[i], right[i], fs::path(o->out) / (stem + "_left.png"),
                              fs::path(o->out) / (stem + "_right.png"));
    }
    std::printf("wrote %zu rectified pairs to %s\n", left.size(), o->out.c_str());
  });
}

void AddRecordCalibration(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand(
      "record-calibration",
      "Render chessboard pairs seen by record-demo's stereo camera (for saki calibrate)");
  struct Options {
    std::string out, board = "9x6";
    double square = 0.03;
    int pairs = 12;
    std::uint64_t seed = 0;
    sim::RecordOptions record;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("-o,--output", o->out, "Folder to write")->required();
  cmd->add_option("--board", o->board, "Inner corners COLSxROWS")->capture_default_str();
  cmd->add_option("--square", o->square, "Square size [m]")->capture_default_str();
  cmd->add_option("--pairs", o->pairs, "Number of views")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Random seed")->capture_default_str();
  cmd->add_option("--width", o->record.width, "Image width [px]")->capture_default_str();
  cmd->add_option("--height", o->record.height, "Image height [px]")->capture_default_str();
  cmd->add_option("--baseline", o->record.baseline, "Stereo baseline [m]")->capture_default_str();
  cmd->callback([o] {
    const auto [columns, rows] = ParseBoard(o->board);
    const int n =
        sim::RecordCalibrationPairs(o->out, o->seed, columns, rows, o->square, o->pairs, o->record);
    std::printf(
        "wrote %d chessboard pairs (%dx%d inner corners, %.3f m squares) to %s, and the "
        "true calibration to true_calibration.json\n",
        n, columns, rows, o->square, o->out.c_str());
  });
}

}  // namespace

void AddPerceptionCommands(CLI::App& app) {
  AddCalibrate(app);
  AddRectify(app);
  AddRecordCalibration(app);
  AddRecordDemo(app);
  AddRecover(app);
  AddStereo(app);
}

}  // namespace saki::cli

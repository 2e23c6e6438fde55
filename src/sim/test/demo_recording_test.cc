#include "sim/demo_recording.h"

#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/assets.h"
#include "core/error.h"
#include "perception/calibration.h"
#include "perception/demonstration.h"
#include "perception/recover.h"
#include "perception/stereo.h"
#include "perception/track.h"
#include "sim/image.h"
#include "skill/demo_track.h"
#include "skill/heuristic_proposer.h"
#include "skill/object_model.h"

namespace saki::sim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path TestDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("saki_demo_recording_test_" + name);
  fs::remove_all(dir);
  return dir;
}

// A small, fast recording: 320 x 240 at 5 Hz.
RecordOptions Small() {
  RecordOptions o;
  o.width = 320;
  o.height = 240;
  o.rate = 5;
  return o;
}

TEST(DemoRecordingTest, FolderIsCompleteAndTheCalibrationProjectsTheObject) {
  const fs::path dir = TestDir("small");
  RecordOptions o = Small();
  const RecordSummary s = RecordDemo("can_disposal", 2, dir, o);
  const perception::Demonstration demo = perception::OpenDemonstration(dir);
  EXPECT_EQ(static_cast<int>(demo.frames.size()), s.frames);
  EXPECT_EQ(demo.mask_ids, (std::vector<std::string>{"bin_0", "can_0", "table_0"}));
  EXPECT_TRUE(demo.has_hand_masks);
  const perception::ObjectTrack truth = perception::LoadTrack(dir / "ground_truth.track.json");
  ASSERT_EQ(truth.frames.size(), demo.frames.size());
  // In every frame with a mask file, the true object centre projects into the mask's bounding
  // box (grown by the mask noise): calibration, camera poses and masks agree.
  int checked = 0;
  for (std::size_t k = 0; k < demo.frames.size(); ++k) {
    const fs::path file = demo.Mask("can_0", demo.frames[k]);
    if (!fs::exists(file)) continue;
    const PngContents png = ReadPng(file);
    const Image<std::uint16_t>& m = png.grey16;
    const RgbImage& rgb = png.rgb;
    const int w = m.width > 0 ? m.width : rgb.width, h = m.width > 0 ? m.height : rgb.height;
    int u0 = w, v0 = h, u1 = -1, v1 = -1;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const bool set = m.width > 0 ? m.at(u, v) != 0 : rgb.at(u, v) != 0;
        if (!set) continue;
        u0 = std::min(u0, u);
        v0 = std::min(v0, v);
        u1 = std::max(u1, u);
        v1 = std::max(v1, v);
      }
    }
    if (u1 < 0) continue;  // hidden (inside the bin)
    const Eigen::Vector3d q = demo.poses[k].X_WC.Inverse() * truth.frames[k].position;
    const double u = demo.calibration.fx * q.x() / q.z() + demo.calibration.cx;
    const double v = demo.calibration.fy * q.y() / q.z() + demo.calibration.cy;
    EXPECT_GE(u, u0 - 3) << "frame " << k;
    EXPECT_LE(u, u1 + 3) << "frame " << k;
    EXPECT_GE(v, v0 - 3) << "frame " << k;
    EXPECT_LE(v, v1 + 3) << "frame " << k;
    ++checked;
  }
  EXPECT_GT(checked, s.frames / 2);
  // Recording again replaces the folder whole; a folder that is not a recording is refused.
  o.rate = 4;
  RecordDemo("can_disposal", 2, dir, o);
  EXPECT_LT(perception::OpenDemonstration(dir).frames.size(), demo.frames.size());
  const fs::path other = TestDir("other");
  fs::create_directories(other);
  std::ofstream(other / "notes.txt") << "keep me";
  try {
    RecordDemo("can_disposal", 2, other, o);
    ADD_FAILURE() << "wrote into a folder that is not a recording";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("is not a recording of record-demo; refusing"));
  }
  EXPECT_TRUE(fs::exists(other / "notes.txt"));
}

// With true_disparity the folder holds the left camera's exact disparity (from the renderer's
// depth): where the true can centre projects, the surface seen lies in front of the centre by at
// most the can's radius, and recovery imports it instead of running stereo.
TEST(DemoRecordingTest, TrueDisparityIsTheRenderedDepth) {
  const fs::path dir = TestDir("true_disparity");
  RecordOptions o = Small();
  o.true_disparity = true;
  RecordDemo("can_disposal", 2, dir, o);
  const perception::Demonstration demo = perception::OpenDemonstration(dir);
  ASSERT_TRUE(demo.has_disparity);
  const perception::ObjectTrack truth = perception::LoadTrack(dir / "ground_truth.track.json");
  const perception::StereoCalibration& cal = demo.calibration;
  int checked = 0;
  for (std::size_t k = 0; k < demo.frames.size(); ++k) {
    const perception::DisparityMap d = perception::ReadPfm(demo.Disparity(demo.frames[k]));
    ASSERT_EQ(d.width, o.width);
    ASSERT_EQ(d.height, o.height);
    const Eigen::Vector3d q = demo.poses[k].X_WC.Inverse() * truth.frames[k].position;
    const int u = static_cast<int>(std::lround(cal.fx * q.x() / q.z() + cal.cx));
    const int v = static_cast<int>(std::lround(cal.fy * q.y() / q.z() + cal.cy));
    if (u < 0 || v < 0 || u >= d.width || v >= d.height) continue;
    const fs::path mask_file = demo.Mask("can_0", demo.frames[k]);
    if (!fs::exists(mask_file)) continue;
    const PngContents mask = ReadPng(mask_file);
    const bool seen = mask.grey16.width > 0 ? mask.grey16.at(u, v) != 0 : mask.rgb.at(u, v) != 0;
    if (!seen) continue;  // hidden there (the hand, the bin)
    ASSERT_TRUE(perception::DisparityMap::Valid(d.at(u, v))) << "frame " << k;
    const double z = cal.fx * cal.baseline / d.at(u, v);
    EXPECT_LE(z, q.z() + 1e-3) << "frame " << k;
    EXPECT_GE(z, q.z() - 0.033 - 0.01) << "frame " << k;
    ++checked;
  }
  EXPECT_GT(checked, 3);
  perception::RecoverOptions options;
  options.object_id = "can_0";
  options.shape.size = Eigen::Vector3d(0.033, 0.122, 0);
  const perception::Recovery r = perception::Recover(demo, options);
  EXPECT_GT(r.depth_seconds, 0);
  EXPECT_LT(perception::CompareTracks(r.track, truth).position_rmse, 0.01);
  // A contact face must be one of a box's faces.
  options.shape.contact_normal = Eigen::Vector3d(0, 1, 1);
  try {
    perception::Recover(demo, options);
    ADD_FAILURE() << "a contact normal off the box's axes was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("contact normal (0, 1, 1) must lie along one of the box's"));
  }
}

perception::ObjectShape Shape(const std::string& cls) {
  perception::ObjectShape s;
  if (cls == "tape") {
    s.size = Eigen::Vector3d(0.05, 0.05, 0);
    s.inner_radius = 0.035;
  } else if (cls == "eraser") {  // a box and its felt face, from its object model (as saki recover)
    const skill::ObjectModel eraser =
        skill::LoadObjectModels(core::AssetPath("objects")).at("eraser");
    s.kind = perception::ObjectShape::Kind::kBox;
    s.size = eraser.size.head<3>();
    s.contact_normal = eraser.contacts.front().X_OC.rotation().matrix().col(2);
  } else if (cls == "cup") {  // a vessel: its wall and bottom, from its object model
    const skill::ObjectModel cup = skill::LoadObjectModels(core::AssetPath("objects")).at("cup");
    s.size = Eigen::Vector3d(cup.size[0], cup.size[1], 0);
    if (cup.hollow) {
      s.inner_radius = cup.hollow->inner_radius;
      s.bottom_thickness = cup.hollow->bottom_thickness;
    }
  } else {
    s.size = Eigen::Vector3d(0.033, 0.122, 0);
  }
  return s;
}

// Phase boundaries found on a recovered 30 Hz track against the generator's true event times
// (on its own noise-only tracks the heuristics stay within 0.1 s; bridged stretches of a
// recovered track widen that).
constexpr double kBoundaryTolerance = 0.2;

// Records a demonstration at 640 × 480, recovers the object's track and checks it against the
// ground truth (the accuracy bound) and, at 30 Hz, that preparation's heuristics find
// its phases.
// A demonstration recorded at 640 × 480 and `rate` Hz, the object's recovered track and the
// recording's ground truth.
struct Recovered {
  std::size_t frames = 0;  // in the recording
  perception::Recovery recovery;
  perception::ObjectTrack truth;
};
Recovered RecordAndRecover(const std::string& task, std::uint64_t seed, const std::string& object,
                           double rate, bool true_disparity = false) {
  const fs::path dir = TestDir(task);
  RecordOptions o;
  o.rate = rate;
  o.true_disparity = true_disparity;
  RecordDemo(task, seed, dir, o);
  const perception::Demonstration demo = perception::OpenDemonstration(dir);
  perception::RecoverOptions options;
  options.object_id = object;
  options.shape = Shape(perception::ClassOfId(object));
  return {demo.frames.size(), perception::Recover(demo, options),
          perception::LoadTrack(dir / "ground_truth.track.json")};
}

// The bounds on a recovered track: 40 % of the recording measured, position RMSE under
// 1 cm, the observable rotation (`angle_deg`: a cylinder's axis, a box's orientation) under 5°,
// observability flags as in the truth.
void ExpectWithinBounds(const perception::TrackErrors& e, std::size_t frames, double angle_deg) {
  EXPECT_GE(e.frames, static_cast<int>(0.4 * frames));
  EXPECT_LT(e.position_rmse, 0.01);
  EXPECT_LT(angle_deg, 5.0);
  EXPECT_EQ(e.observability_mismatches, 0);
}

// An eraser's recovery (a box: its orientation up to the half turns) within the bounds.
void ExpectEraserWithinBounds(const Recovered& rec, const char* what) {
  const perception::TrackErrors e =
      perception::CompareTracks(rec.recovery.track, rec.truth, /*symmetric_box=*/true);
  std::printf("%s: %d measured frames of %zu, position RMSE %.1f mm, orientation RMSE %.2f deg\n",
              what, e.frames, rec.frames, 1e3 * e.position_rmse, e.orientation_rmse_deg);
  ExpectWithinBounds(e, rec.frames, e.orientation_rmse_deg);
}

// Returns the recovered track.
perception::ObjectTrack CheckRecovery(const std::string& task, std::uint64_t seed,
                                      const std::string& object, const std::string& entity,
                                      double rate, bool check_phases) {
  const Recovered rec = RecordAndRecover(task, seed, object, rate);
  const perception::Recovery& r = rec.recovery;
  const perception::ObjectTrack& truth = rec.truth;
  const perception::TrackErrors e = perception::CompareTracks(r.track, truth);
  std::printf(
      "%s seed %llu: %d measured frames of %zu, position RMSE %.1f mm, axis RMSE %.2f deg\n",
      task.c_str(), static_cast<unsigned long long>(seed), e.frames, rec.frames,
      1e3 * e.position_rmse, e.axis_rmse_deg);
  ExpectWithinBounds(e, rec.frames, e.axis_rmse_deg);
  for (const perception::TrackFrame& f : r.track.frames) {
    EXPECT_EQ(f.measured, f.rotation == perception::RotationObserved::kAxis);
    EXPECT_FALSE(f.orientation.has_value());  // a cylinder's spin stays unspecified
  }
  const Eigen::Vector3d got = r.track.entity(entity).pose.translation();
  const Eigen::Vector3d want = truth.entity(entity).pose.translation();
  EXPECT_LT((got - want).norm(), 0.03) << entity;
  EXPECT_TRUE(r.transport.has_value());
  if (r.transport) {
    EXPECT_LT(r.transport->first, r.transport->second);
  }
  // Until the hand reaches it the object rests on the table: those frames share one pose,
  // standing on the table's top (docs/perception.md, step 9), at the true height within 3 mm.
  EXPECT_FALSE(r.resting.empty());
  if (!r.resting.empty()) {
    const perception::RestingSpan& rest = r.resting.front();
    EXPECT_EQ(rest.support, "table_0");
    EXPECT_EQ(rest.begin, r.track.frames.front().t);
    EXPECT_GE(rest.frames, 3);
    const perception::TrackFrame& first = r.track.frames.front();
    for (const perception::TrackFrame& f : r.track.frames) {
      if (f.t > rest.end || !f.measured) continue;
      EXPECT_EQ(f.position, first.position) << "t = " << f.t;
    }
    EXPECT_LT(std::abs(first.position.z() - truth.frames.front().position.z()), 0.003);
  }
  if (!check_phases) return r.track;
  // Preparation's heuristics find the phases on the recovered (noisier, bridged) track.
  const skill::DemoTruth t = skill::GenerateDemoMotion(task, seed).truth;
  const skill::Proposal p =
      skill::ProposeHeuristic(r.track, task, skill::LoadObjectModels(core::AssetPath("objects")));
  EXPECT_TRUE(skill::CheckProposal(p, r.track).empty());
  const std::vector<std::pair<const char*, std::pair<int, double>>> boundaries = {
      {"attach", {p.transport_first_sample, t.attach}},
      {"lift end", {p.adaptation.lift_end_sample, t.lift_end}},
      {"interaction start", {p.adaptation.interaction_start_sample, t.interaction_start}},
      {"stop", {p.transport_last_sample, t.stop}}};
  for (const auto& [name, b] : boundaries) {
    const double found = r.track.frames[static_cast<std::size_t>(b.first)].t;
    std::printf("  %s: %.3f s (truly %.3f s)\n", name, found, b.second);
    EXPECT_LE(std::abs(found - b.second), kBoundaryTolerance) << name;
  }
  return r.track;
}

// A track file's text without its "source" line (which names the folder it was recovered from).
std::string TextWithoutSource(const fs::path& file) {
  std::ifstream in(file);
  std::string text, line;
  while (std::getline(in, line)) {
    if (line.find("\"source\":") == std::string::npos) text += line + "\n";
  }
  return text;
}

// Seed 1 at 640 x 480 and 30 Hz is also the recording the bundled can track was recovered from
// (scripts/regenerate-assets.sh): recovering it again gives that track. Bit for bit on the
// machine that wrote it; elsewhere the last bits of the arithmetic may differ (the libraries pick
// code paths by CPU: measured 2026-12-21, the positions of the frames at rest differed by 3e-15
// m), and the robust fits of a few poorly constrained frames (the can inside the bin) amplify
// that to millimetres — so the frames, their flags and the poses are compared, not the text.
TEST(DemoRecordingSlowTest, RecoveredCanTrackWithinOneCentimetreAndItsPhasesFound) {
  const perception::ObjectTrack track =
      CheckRecovery("can_disposal", 1, "can_0", "bin_0", 30, true);
  const fs::path dir = TestDir("bundled");
  fs::create_directories(dir);
  perception::SaveTrack(dir / "recovered.track.json", track);
  const bool identical = TextWithoutSource(dir / "recovered.track.json") ==
                         TextWithoutSource(core::AssetPath("demos/can_disposal.track.json"));
  const perception::ObjectTrack bundled =
      perception::LoadTrack(core::AssetPath("demos/can_disposal.track.json"));
  ASSERT_EQ(track.frames.size(), bundled.frames.size())
      << "assets/demos/can_disposal.track.json is not what the code recovers from its recording";
  for (std::size_t k = 0; k < track.frames.size(); ++k) {
    EXPECT_EQ(track.frames[k].t, bundled.frames[k].t) << "frame " << k;
    EXPECT_EQ(track.frames[k].measured, bundled.frames[k].measured) << "frame " << k;
    EXPECT_EQ(track.frames[k].rotation, bundled.frames[k].rotation) << "frame " << k;
  }
  const perception::TrackErrors d = perception::CompareTracks(track, bundled);
  std::printf(
      "  against the bundled track: %s; position RMSE %.2g mm (max %.2g), axis RMSE %.2g deg\n",
      identical ? "identical" : "not bit for bit", 1e3 * d.position_rmse, 1e3 * d.position_max,
      d.axis_rmse_deg);
  EXPECT_EQ(d.observability_mismatches, 0);
  EXPECT_LT(d.position_rmse, 0.003);
  EXPECT_LT(d.position_max, 0.01);
  EXPECT_LT(d.axis_rmse_deg, 2.0)
      << "assets/demos/can_disposal.track.json is not what the code recovers from its recording";
}

// A set-down (docs/perception.md, step 9): the cup is put down beside the tray and let go. While
// the hand still holds it there its fits read high (its rim under the fingers); the frames of
// that stay take the pose it rests in after the release, standing on the table. Pouring seed 1
// at 10 Hz (640 x 480).
TEST(DemoRecordingSlowTest, RecoveredCupIsSetDownWhereItThenRests) {
  const Recovered rec = RecordAndRecover("pouring", 1, "cup_0", 10);
  const perception::Recovery& r = rec.recovery;
  const perception::TrackErrors e = perception::CompareTracks(r.track, rec.truth);
  std::printf(
      "pouring seed 1: %d measured frames of %zu, position RMSE %.1f mm, axis RMSE %.2f deg\n",
      e.frames, rec.frames, 1e3 * e.position_rmse, e.axis_rmse_deg);
  ExpectWithinBounds(e, rec.frames, e.axis_rmse_deg);
  ASSERT_FALSE(r.resting.empty());
  const perception::RestingSpan& rest = r.resting.back();
  std::printf("  at rest from %.2f s on %s; set down: %d frames held there, %d arriving shifted\n",
              rest.begin, rest.support.c_str(), rest.set_down.stay, rest.set_down.shifted);
  EXPECT_EQ(rest.support, "table_0");
  EXPECT_GE(rest.set_down.stay, 3);
  const perception::TrackFrame& last = r.track.frames.back();
  int stay = 0;
  for (const perception::TrackFrame& f : r.track.frames) {
    if (f.measured && f.t < rest.begin && f.position == last.position) ++stay;
  }
  EXPECT_EQ(stay, rest.set_down.stay);
  EXPECT_LT(std::abs(last.position.z() - rec.truth.frames.back().position.z()), 0.003);
}

// [deg] The angle between two box rotations, up to the box's half turns (its fits may be any).
double BoxAngleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  double best = a.angularDistance(b);
  for (int axis = 0; axis < 3; ++axis) {
    const Eigen::Quaterniond half(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::Unit(axis)));
    best = std::min(best, a.angularDistance(b * half));
  }
  return best * 180 / std::numbers::pi;
}

// The eraser (a 15 x 5 x 4 cm box): lying on the table, its 5 and 4 cm sides look alike to its
// points and outline, but rolled the wrong way its fit sinks ~1 cm into the table, which is solid
// (RecoverOptions::solid_classes); pressed on the wall board, mostly under the hand, only its
// outline tells its sides apart (docs/perception.md, step 4), and its felt face is what touches
// the board (ObjectShape::contact_normal). Seed 5 at 30 Hz: 26.6 deg before the table was solid
// to the fits, 3.4 deg since (2.9 deg on 2026-12-19); over seeds 0-9 the median errors are
// 4.7 mm and 3.3 deg, the worst 5.4 mm and 4.8 deg (seed 7, turning onto the board; 6.7 deg
// before the felt face and the silhouette check's margin, 2026-12-23).
TEST(DemoRecordingSlowTest, RecoveredEraserTrackWithinOneCentimetreAndFiveDegrees) {
  const Recovered rec = RecordAndRecover("wiping", 5, "eraser_0", 30);
  const perception::Recovery& r = rec.recovery;
  const perception::ObjectTrack& truth = rec.truth;
  ExpectEraserWithinBounds(rec, "wiping seed 5");
  // The hand's hold (docs/perception.md, step 7): measured in its touches before the lift (the
  // grip record-demo gives it is from above, the palm on the eraser's back), and it weighed the
  // fits of the frames it touches.
  ASSERT_TRUE(r.hold.has_value());
  std::printf("  hold (%.2f, %.2f, %.2f) from %d frames, %d checked, %d changed\n",
              r.hold->direction.x(), r.hold->direction.y(), r.hold->direction.z(),
              r.hold->reference_frames, r.hold->frames_checked, r.hold->frames_changed);
  EXPECT_GE(r.hold->reference_frames, 3);
  EXPECT_GE(r.hold->frames_checked, static_cast<int>(0.2 * rec.frames));
  // The backward pass (step 7) fitted most frames again from the frame after them; each fit it
  // added is a candidate the path may or may not choose.
  std::printf("  backward pass: %d fitted, %d added, %d chosen\n", r.backward.frames_fitted,
              r.backward.added, r.backward.chosen);
  EXPECT_GE(r.backward.frames_fitted, static_cast<int>(0.3 * rec.frames));
  EXPECT_LE(r.backward.chosen, r.backward.added);
  EXPECT_LE(r.backward.added, r.backward.frames_fitted);
  EXPECT_EQ(r.backward.pieces, 1);
  // The pass in pieces (a recording longer than backward_pass_memory_mb holds: 4 MB here, about
  // 20 frames' worth): each chain starts again at a piece's end; the bounds still hold.
  {
    perception::RecoverOptions options;
    options.object_id = "eraser_0";
    options.shape = Shape("eraser");
    options.backward_pass_memory_mb = 4;
    const fs::path dir = fs::temp_directory_path() / "saki_demo_recording_test_wiping";
    const Recovered in_pieces{
        rec.frames, perception::Recover(perception::OpenDemonstration(dir), options), rec.truth};
    EXPECT_GT(in_pieces.recovery.backward.pieces, 3);
    EXPECT_GT(in_pieces.recovery.backward.frames_fitted, 0);
    ExpectEraserWithinBounds(in_pieces, "wiping seed 5, the backward pass in pieces");
  }
  for (const perception::TrackFrame& f : r.track.frames) {
    EXPECT_EQ(f.measured, f.rotation == perception::RotationObserved::kFull);
    EXPECT_EQ(f.measured, f.orientation.has_value());
  }
  // The board's face (what the wiping is relative to); its edges are partly outside the view,
  // so its centre is not checked.
  const core::SE3& board = truth.entity("board_0").pose;
  const Eigen::Vector3d offset = r.track.entity("board_0").pose.translation() - board.translation();
  EXPECT_LT(std::abs(offset.dot(board.rotation().matrix().col(2))), 0.01);
  // Pressed on the board while wiping, the eraser lies flush on the recovered board's face
  // (RecoverOptions::flush_on_plates): its felt face (±z, the box's half turns alike) parallel to
  // it and on it.
  const perception::TrackEntity& plate = r.track.entity("board_0");
  const Eigen::Vector3d n = plate.pose.rotation().matrix().col(2);
  const Eigen::Vector3d surface = plate.pose * Eigen::Vector3d(0, 0, 0.5 * plate.size.z());
  const Eigen::VectorXd size =
      skill::LoadObjectModels(core::AssetPath("objects")).at("eraser").size;
  int flush = 0;
  for (const perception::TrackFrame& f : r.track.frames) {
    if (!f.measured || !f.orientation) continue;
    const Eigen::Matrix3d R = f.orientation->toRotationMatrix();
    for (const double sign : {1.0, -1.0}) {
      const Eigen::Vector3d face = sign * R.col(2);
      const double half = 0.5 * size[2];
      if (face.dot(-n) > 1 - 1e-9 && std::abs(n.dot(f.position + half * face - surface)) < 1e-9) {
        ++flush;
      }
    }
  }
  std::printf("  %d frames flush on the board\n", flush);
  EXPECT_GE(flush, 10);
  ASSERT_TRUE(r.transport.has_value());
  EXPECT_LT(r.transport->first, r.transport->second);
  // Turned starts (step 4) are fitted only where the rotation prior held a fit back, six at
  // most per frame; what they add is a candidate like any other.
  std::printf("  turned starts: %d frames, %d added, %d chosen\n", r.turned.frames_strained,
              r.turned.added, r.turned.chosen);
  EXPECT_LE(r.turned.added, 6 * r.turned.frames_strained);
  EXPECT_LE(r.turned.chosen, r.turned.added);
  // Standing on a support (step 9): until the hand moves it, the eraser stands on the table, and
  // the frames the hand already touches there read level — within 1.5 deg of the truth (0.47 deg
  // at most here; 3.0 deg with RecoverOptions::level_on_supports off: the fits tilted).
  std::printf("  standing on a support: %d frames turned level, by %.1f deg at most\n",
              r.levelled.frames, r.levelled.max_turn * 180 / std::numbers::pi);
  EXPECT_GT(r.levelled.frames, 0);
  const Eigen::Vector3d rest = truth.frames.front().position;
  int resting = 0;
  for (const perception::TrackFrame& f : r.track.frames) {
    if (!f.measured) continue;
    for (const perception::TrackFrame& g : truth.frames) {
      if (std::abs(g.t - f.t) > 1e-6 || (g.position - rest).norm() > 0.001) continue;
      ++resting;
      EXPECT_LT(BoxAngleDeg(*f.orientation, *g.orientation), 1.5) << "at " << f.t << " s";
    }
  }
  EXPECT_GE(resting, 5);
}

// A fast turn (docs/perception.md, step 4, turned starts): in wiping seed 19 the hand turns the
// eraser 90 deg in 0.7 s toward the board (up to 190 deg/s, 1.1-1.9 s), mostly hidden under it.
// The rotation prior held every forward fit behind the turn, and frames 37-69 deg off were kept
// (18.7 deg RMSE). Fits from turned starts, which the data prefers by far, are candidates there;
// the path chose them in four frames of the turn, and the frames of the turn that disagree with
// their neighbours are then let go and bridged (step 8): no measured frame is more than 15 deg
// off (10.2 deg at most, 4.65 deg RMSE on 2026-12-24's machine; 4.22 deg since standing on a
// support, step 9).
TEST(DemoRecordingSlowTest, RecoveredEraserThroughAFastTurn) {
  const Recovered rec = RecordAndRecover("wiping", 19, "eraser_0", 30);
  const perception::Recovery& r = rec.recovery;
  // The bounds; the hand hides more of this recording than of seed 5's (a third of it is
  // measured: 53 of 155 frames before the turned starts, 47 since).
  const perception::TrackErrors e =
      perception::CompareTracks(r.track, rec.truth, /*symmetric_box=*/true);
  std::printf(
      "wiping seed 19: %d measured frames of %zu, position RMSE %.1f mm, orientation "
      "RMSE %.2f deg\n",
      e.frames, rec.frames, 1e3 * e.position_rmse, e.orientation_rmse_deg);
  EXPECT_GE(e.frames, static_cast<int>(0.25 * rec.frames));
  EXPECT_LT(e.position_rmse, 0.01);
  EXPECT_LT(e.orientation_rmse_deg, 5.0);
  EXPECT_EQ(e.observability_mismatches, 0);
  std::printf("  turned starts: %d frames, %d added, %d chosen\n", r.turned.frames_strained,
              r.turned.added, r.turned.chosen);
  EXPECT_GT(r.turned.chosen, 0);
  double worst = 0;
  for (const perception::TrackFrame& f : r.track.frames) {
    if (!f.measured) continue;
    for (const perception::TrackFrame& g : rec.truth.frames) {
      if (std::abs(g.t - f.t) > 1e-6 || !f.orientation || !g.orientation) continue;
      worst = std::max(worst, BoxAngleDeg(*f.orientation, *g.orientation));
    }
  }
  std::printf("  the worst measured frame %.1f deg off\n", worst);
  EXPECT_LT(worst, 15.0);
}

}  // namespace
}  // namespace saki::sim

namespace saki::sim {
namespace {

// With exact depth (RecordOptions::true_disparity, as a user's better stereo would give) the
// eraser lying on the table is found too: block matching smears its disparity over the table
// beside it, exact disparity does not, so a mask a pixel short of the silhouette once put the
// true pose's edge samples in front of the table seen behind them, and every fit at rest was
// rejected (wiping seed 3: 24 of 84 frames measured, none at rest); and the frames at rest are
// kept across the hand's long gap (ConsistentPath links over it).
TEST(DemoRecordingSlowTest, WithExactDepthTheEraserAtRestIsFound) {
  const Recovered rec = RecordAndRecover("wiping", 3, "eraser_0", 15, /*true_disparity=*/true);
  const perception::Recovery& r = rec.recovery;
  ExpectEraserWithinBounds(rec, "wiping seed 3, exact depth");
  ASSERT_FALSE(r.resting.empty());
  EXPECT_EQ(r.resting.front().support, "table_0");
  EXPECT_EQ(r.resting.front().begin, 0.0);
  EXPECT_GE(r.resting.front().frames, 5);
}

TEST(CalibrationSlowTest, RenderedChessboardsGiveTheTrueCamera) {
  const fs::path dir = TestDir("calibration");
  RecordOptions o;
  RecordCalibrationPairs(dir, 3, 9, 6, 0.03, 10, o);
  // A pair without a board is skipped and listed.
  RgbImage blank(o.width, o.height, 3);
  std::fill(blank.data.begin(), blank.data.end(), 128);
  WritePng(dir / "left_99.png", blank);
  WritePng(dir / "right_99.png", blank);
  const auto left = perception::MatchFiles((dir / "left_*.png").string());
  const auto right = perception::MatchFiles((dir / "right_*.png").string());
  const perception::StereoCalibrationResult r =
      perception::CalibrateStereo(left, right, {9, 6, 0.03});
  const perception::StereoCalibration truth =
      perception::LoadStereoCalibration(dir / "true_calibration.json");
  std::printf("calibration: %zu pairs used, RMS %.3f px, fx %.2f (true %.2f), baseline %.4f m\n",
              r.used.size(), r.rms, r.calibration.raw->left_matrix[0], truth.fx,
              r.calibration.baseline);
  ASSERT_EQ(r.skipped.size(), 1u);
  EXPECT_THAT(r.skipped[0], HasSubstr("left_99.png: board not found"));
  EXPECT_LT(r.rms, 0.5);
  const Eigen::VectorXd& K = r.calibration.raw->left_matrix;
  EXPECT_NEAR(K[0], truth.fx, 0.01 * truth.fx);
  EXPECT_NEAR(K[4], truth.fy, 0.01 * truth.fy);
  EXPECT_NEAR(K[2], truth.cx, 4.0);
  EXPECT_NEAR(K[5], truth.cy, 4.0);
  EXPECT_NEAR(r.calibration.baseline, truth.baseline, 0.01 * truth.baseline);
  // Rectified, the board's corners lie on the same rows in both images.
  perception::SaveStereoCalibration(dir / "calibration.json", r.calibration);
  perception::RectifyPair(r.calibration, left[0], right[0], dir / "rect_left.png",
                          dir / "rect_right.png");
  const auto lc = perception::FindChessboard(dir / "rect_left.png", {9, 6, 0.03});
  const auto rc = perception::FindChessboard(dir / "rect_right.png", {9, 6, 0.03});
  ASSERT_EQ(lc.size(), 54u);
  ASSERT_EQ(rc.size(), 54u);
  double worst_row = 0, mean_disparity = 0;
  for (std::size_t i = 0; i < lc.size(); ++i) {
    worst_row = std::max(worst_row, std::abs(lc[i].y() - rc[i].y()));
    mean_disparity += (lc[i].x() - rc[i].x()) / double(lc.size());
  }
  std::printf("rectified pair: worst row difference %.3f px, mean disparity %.1f px\n", worst_row,
              mean_disparity);
  EXPECT_LT(worst_row, 0.75);
  EXPECT_GT(mean_disparity, 0);
  // Swapped cameras are named as such.
  try {
    perception::CalibrateStereo(right, left, {9, 6, 0.03});
    ADD_FAILURE() << "swapped images calibrated";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("are the left and right images swapped?"));
  }
}

}  // namespace
}  // namespace saki::sim

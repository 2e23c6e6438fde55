#include "perception/demonstration.h"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <set>

#include "core/error.h"
#include "core/format.h"
#include "core/json_codec.h"

namespace saki::core::json {

template <>
struct Fields<perception::StereoCalibration::Raw> {
  static constexpr const char* kName = "RawStereo";
  static constexpr const char* kDoc =
      "The raw cameras and their rectification (OpenCV stereoCalibrate/stereoRectify results).";
  static void Describe(FieldTable<perception::StereoCalibration::Raw>& f) {
    using R = perception::StereoCalibration::Raw;
    const Integer size{.min = 1, .max = 100000};
    f.Add("width", &R::width, "[px] raw image width", size);
    f.Add("height", &R::height, "[px] raw image height", size);
    const NumberList m33{.min_items = 9, .max_items = 9};
    const NumberList m34{.min_items = 12, .max_items = 12};
    const NumberList dist{.min_items = 4, .max_items = 14};
    f.Add("left_matrix", &R::left_matrix, "left intrinsics K1, 3 x 3 row-major", m33);
    f.Add("right_matrix", &R::right_matrix, "right intrinsics K2, 3 x 3 row-major", m33);
    f.Add("left_distortion", &R::left_distortion, "left distortion (k1, k2, p1, p2, k3, ...)",
          dist);
    f.Add("right_distortion", &R::right_distortion, "right distortion", dist);
    f.Add("left_rectification", &R::left_rectification, "R1, 3 x 3 row-major", m33);
    f.Add("right_rectification", &R::right_rectification, "R2, 3 x 3 row-major", m33);
    f.Add("left_projection", &R::left_projection, "P1, 3 x 4 row-major", m34);
    f.Add("right_projection", &R::right_projection, "P2, 3 x 4 row-major", m34);
  }
};

template <>
struct Fields<perception::StereoCalibration> {
  static constexpr const char* kName = "StereoCalibration";
  static constexpr const char* kDoc =
      "Rectified stereo calibration: one pinhole shared by both rectified cameras, the right one "
      "`baseline` metres along the left camera's +x axis.";
  static void Describe(FieldTable<perception::StereoCalibration>& f) {
    using C = perception::StereoCalibration;
    f.Add("format", &C::format, "format and version",
          Constant{perception::kStereoCalibrationFormat});
    const Integer size{.min = 1, .max = 100000};
    f.Add("width", &C::width, "[px] rectified image width", size);
    f.Add("height", &C::height, "[px] rectified image height", size);
    const Number positive{.min = 0, .min_exclusive = true};
    f.Add("fx", &C::fx, "[px] focal length along x", positive);
    f.Add("fy", &C::fy, "[px] focal length along y", positive);
    f.Add("cx", &C::cx, "[px] principal point x (pixel centres at integers)");
    f.Add("cy", &C::cy, "[px] principal point y");
    f.Add("baseline", &C::baseline, "[m] right camera along the left camera's +x", positive);
    f.Add("rms_reprojection", &C::rms_reprojection,
          "[px] RMS reprojection error of the calibration; 0 for a synthetic camera",
          Number{.min = 0});
    f.Add("raw", &C::raw, "raw cameras and rectification; null when rectified by construction",
          Nullable<Object>{});
  }
};

}  // namespace saki::core::json

namespace saki::perception {
namespace fs = std::filesystem;

StereoCalibration ReadStereoCalibration(const core::json::Document& doc) {
  StereoCalibration c = core::json::ReadRoot<StereoCalibration>(doc);
  if (doc.ok()) {
    if (c.cx < 0 || c.cx > c.width) {
      doc.AddProblem("/cx", "principal point outside the image width", core::Format("%g", c.cx));
    }
    if (c.cy < 0 || c.cy > c.height) {
      doc.AddProblem("/cy", "principal point outside the image height", core::Format("%g", c.cy));
    }
  }
  return c;
}

StereoCalibration LoadStereoCalibration(const fs::path& file) {
  const auto doc = core::json::Document::Load(file);
  StereoCalibration c = ReadStereoCalibration(doc);
  doc.ThrowIfProblems();
  return c;
}

void SaveStereoCalibration(const fs::path& file, const StereoCalibration& c) {
  StereoCalibration out = c;
  out.format = kStereoCalibrationFormat;
  SAKI_THROW_UNLESS(c.width > 0 && c.height > 0 && c.fx > 0 && c.fy > 0 && c.baseline > 0,
                    file.string() +
                        ": refusing to write an invalid calibration (sizes, focal "
                        "lengths and baseline must be positive)");
  core::json::WriteFile(file, core::json::ToJson(out));
}

std::string StereoCalibrationSchema() {
  return core::json::SchemaOf<StereoCalibration>("SAKI rectified stereo calibration").dump(2) +
         "\n";
}

core::SE3 CameraPoseFromOpenGl(const core::SE3& X_W_gl) {
  Eigen::Matrix3d R = X_W_gl.rotation().matrix();
  R.col(1) = -R.col(1);
  R.col(2) = -R.col(2);
  return core::SE3(core::SO3::FromMatrix(R), X_W_gl.translation());
}

void WriteCameraPoses(const fs::path& file, const std::vector<CameraPose>& poses) {
  const fs::path tmp = file.string() + ".tmp";
  {
    std::ofstream out(tmp);
    SAKI_THROW_UNLESS(out, "cannot write " + tmp.string());
    for (const CameraPose& p : poses) {
      core::json::Json line;
      line["frame"] = p.frame;
      line["t"] = p.t;
      const Eigen::Quaterniond q = p.X_WC.rotation().ToQuaternion();
      const Eigen::Vector3d x = p.X_WC.translation();
      line["pose"] = {{"position", {x.x(), x.y(), x.z()}},
                      {"orientation", {q.w(), q.x(), q.y(), q.z()}}};
      out << line.dump() << "\n";
    }
    out.flush();
    SAKI_THROW_UNLESS(out, "failed writing " + tmp.string());
  }
  fs::rename(tmp, file);
}

std::vector<CameraPose> ReadCameraPoses(const fs::path& file) {
  std::ifstream in(file);
  SAKI_THROW_UNLESS(in, "cannot read " + file.string());
  std::vector<CameraPose> poses;
  std::string text;
  for (int line = 1; std::getline(in, text); ++line) {
    if (std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c); }))
      continue;
    const std::string label = file.string() + ":" + std::to_string(line);
    const auto doc = core::json::Document::Parse(text, label);
    core::json::ObjectReader top = doc.root().Object();
    CameraPose p;
    p.frame = static_cast<int>(top.Required("frame").Integer(0, 999999));
    p.t = top.Required("t").Number();
    core::json::ObjectReader pose = top.Required("pose").Object();
    const Eigen::Vector3d x = pose.Required("position").Vector3();
    const Eigen::Quaterniond q = pose.Required("orientation").UnitQuaternion().normalized();
    pose.Finish();
    top.Finish();
    doc.ThrowIfProblems();
    p.X_WC = core::SE3(core::SO3::FromQuaternion(q), x);
    if (!poses.empty()) {
      SAKI_THROW_UNLESS(p.frame > poses.back().frame,
                        core::Format("%s: frame %d does not follow frame %d", label.c_str(),
                                     p.frame, poses.back().frame));
      SAKI_THROW_UNLESS(p.t > poses.back().t, core::Format("%s: time %.6f s does not follow %.6f s",
                                                           label.c_str(), p.t, poses.back().t));
    }
    poses.push_back(p);
  }
  SAKI_THROW_UNLESS(!poses.empty(), file.string() + ": no camera poses");
  return poses;
}

std::string FrameStem(int frame) { return core::Format("%06d", frame); }

fs::path Demonstration::Left(int frame) const {
  return dir / "frames" / (FrameStem(frame) + "_left.png");
}
fs::path Demonstration::Right(int frame) const {
  return dir / "frames" / (FrameStem(frame) + "_right.png");
}
fs::path Demonstration::Mask(const std::string& id, int frame) const {
  return dir / "masks" / id / (FrameStem(frame) + ".png");
}
fs::path Demonstration::HandMask(int frame) const {
  return dir / "hand_masks" / (FrameStem(frame) + ".png");
}
fs::path Demonstration::Disparity(int frame) const {
  return dir / "disparity" / (FrameStem(frame) + ".pfm");
}

Demonstration OpenDemonstration(const fs::path& dir) {
  SAKI_THROW_UNLESS(fs::is_directory(dir),
                    "demonstration folder " + dir.string() + " does not exist or is not a folder");
  Demonstration demo;
  demo.dir = dir;
  const fs::path calibration = dir / "calibration.json";
  SAKI_THROW_UNLESS(fs::exists(calibration), calibration.string() + " is missing");
  demo.calibration = LoadStereoCalibration(calibration);
  const fs::path poses = dir / "camera_poses.jsonl";
  SAKI_THROW_UNLESS(fs::exists(poses), poses.string() + " is missing");
  demo.poses = ReadCameraPoses(poses);
  const fs::path frames = dir / "frames";
  SAKI_THROW_UNLESS(fs::is_directory(frames), frames.string() + " is missing");
  const std::string suffix = "_left.png";
  for (const auto& entry : fs::directory_iterator(frames)) {
    const std::string name = entry.path().filename().string();
    if (name.size() != 6 + suffix.size() || name.substr(6) != suffix) continue;
    if (!std::all_of(name.begin(), name.begin() + 6,
                     [](unsigned char c) { return std::isdigit(c); }))
      continue;
    demo.frames.push_back(std::stoi(name.substr(0, 6)));
  }
  std::sort(demo.frames.begin(), demo.frames.end());
  SAKI_THROW_UNLESS(demo.frames.size() >= 2,
                    frames.string() + ": fewer than two NNNNNN_left.png frames");
  std::map<int, const CameraPose*> pose_of;
  for (const CameraPose& p : demo.poses) pose_of[p.frame] = &p;
  std::vector<CameraPose> ordered;
  for (int f : demo.frames) {
    SAKI_THROW_UNLESS(fs::exists(demo.Right(f)), demo.Right(f).string() + " is missing (frame " +
                                                     FrameStem(f) + " has a left image)");
    const auto it = pose_of.find(f);
    SAKI_THROW_UNLESS(it != pose_of.end(),
                      poses.string() + ": no pose for frame " + std::to_string(f));
    ordered.push_back(*it->second);
  }
  demo.poses = std::move(ordered);
  const fs::path masks = dir / "masks";
  SAKI_THROW_UNLESS(fs::is_directory(masks), masks.string() + " is missing");
  for (const auto& entry : fs::directory_iterator(masks)) {
    if (entry.is_directory()) demo.mask_ids.push_back(entry.path().filename().string());
  }
  std::sort(demo.mask_ids.begin(), demo.mask_ids.end());
  demo.has_hand_masks = fs::is_directory(dir / "hand_masks");
  demo.has_disparity = fs::is_directory(dir / "disparity");
  return demo;
}

std::string ClassOfId(const std::string& id) {
  const std::size_t underscore = id.find_last_of('_');
  if (underscore == std::string::npos || underscore == 0 || underscore + 1 == id.size()) return id;
  const bool digits = std::all_of(id.begin() + static_cast<long>(underscore) + 1, id.end(),
                                  [](unsigned char c) { return std::isdigit(c); });
  return digits ? id.substr(0, underscore) : id;
}

}  // namespace saki::perception

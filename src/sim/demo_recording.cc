#include "sim/demo_recording.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "core/assets.h"
#include "core/error.h"
#include "core/format.h"
#include "perception/demonstration.h"
#include "perception/stereo.h"
#include "perception/track.h"
#include "sim/image.h"
#include "sim/mjcf.h"
#include "sim/renderer.h"
#include "skill/demo_track.h"
#include "skill/object_model.h"

namespace saki::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

double MinJerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10 + u * (-15 + 6 * u));
}

// The manipulated object as rendered, from its object model (assets/objects/<class>.object.json):
// a hollow cylinder as a ring of wall segments (with a bottom for a vessel).
TaskObject ManipulatedObject(const skill::DemoMotion& m) {
  const skill::ObjectModel model =
      skill::LoadObjectModel(core::AssetPath("objects/" + m.object_class + ".object.json"));
  TaskObject o;
  o.body = m.object_id;
  o.class_name = m.object_class;
  o.mocap = true;
  o.speckled = true;
  o.mass = 0.1;  // unused (mocap), but MuJoCo wants ring segments to have mass
  o.geometry.size = model.size;
  if (model.shape == skill::ShapeKind::kCylinder) {
    o.geometry.shape = scene::Shape::kCylinder;
    if (model.hollow) {
      o.ring_inner_radius = model.hollow->inner_radius;
      o.bottom = model.hollow->bottom_thickness > 0;
    }
  } else if (model.shape == skill::ShapeKind::kBox) {
    o.geometry.shape = scene::Shape::kBox;
  } else {
    throw Error("record-demo: no rendering for the shape of object class \"" + m.object_class +
                "\"");
  }
  const std::map<std::string, Vector3d> colours = {{"can", {0.75, 0.15, 0.12}},
                                                   {"tape", {0.85, 0.7, 0.2}},
                                                   {"cup", {0.2, 0.45, 0.8}},
                                                   {"eraser", {0.2, 0.6, 0.3}}};
  const auto it = colours.find(m.object_class);
  o.rgb = it != colours.end() ? it->second : Vector3d(0.6, 0.3, 0.6);
  return o;
}

TaskObject StaticEntity(const perception::TrackEntity& e) {
  TaskObject o;
  o.body = e.id;
  o.class_name = e.class_name;
  o.pose = e.pose;
  o.geometry.shape = scene::Shape::kBox;
  o.geometry.size = e.size;
  o.speckled = true;
  if (e.class_name == "bin" || e.class_name == "basket" || e.class_name == "tray") {
    o.geometry.opening = scene::Opening{};
  }
  const std::map<std::string, Vector3d> colours = {{"table", {0.62, 0.48, 0.33}},
                                                   {"bin", {0.3, 0.3, 0.34}},
                                                   {"basket", {0.55, 0.35, 0.6}},
                                                   {"tray", {0.8, 0.8, 0.75}},
                                                   {"board", {0.92, 0.92, 0.9}}};
  const auto it = colours.find(e.class_name);
  o.rgb = it != colours.end() ? it->second : Vector3d(0.5, 0.5, 0.5);
  return o;
}

// Where the hand holds the object, in the object frame: palm position and R_OH (hand x toward
// the object, z along the object's upright axis).
struct Grip {
  core::SE3 X_OH;
  Vector3d away_W;  // from the object toward the forearm, at the grasp
};

Grip ChooseGrip(const skill::DemoMotion& m, const TaskObject& object, const Vector3d& camera,
                std::mt19937_64& rng) {
  const core::SE3 X_WO = m.pose(m.truth.attach);
  const Matrix3d R_WO = X_WO.rotation().matrix();
  Vector3d g_W, up_W;
  double reach;
  if (object.class_name == "eraser") {  // from above, the palm on its back
    g_W = R_WO.col(2);
    up_W = R_WO.col(0);
    reach = 0.5 * object.geometry.size[2] + 0.012;
  } else {  // from the side, the palm on the far side of the object (fingers wrap the near side)
    Vector3d view = X_WO.translation() - camera;
    view.z() = 0;
    view.normalize();
    const double turn = std::uniform_real_distribution<>(0.5, 1.3)(rng) *
                        (std::uniform_real_distribution<>(0, 1)(rng) < 0.5 ? -1 : 1);
    g_W = Eigen::AngleAxisd(turn, Vector3d::UnitZ()) * view;
    up_W = R_WO.col(2);
    reach = object.geometry.size[0] + 0.012;
  }
  Matrix3d R_WH;
  R_WH.col(0) = -g_W;
  R_WH.col(2) = (up_W - up_W.dot(g_W) * g_W).normalized();
  R_WH.col(1) = R_WH.col(2).cross(R_WH.col(0));
  const core::SE3 X_WH(core::SO3::FromMatrix(R_WH), X_WO.translation() + g_W * reach);
  return {X_WO.Inverse() * X_WH, g_W};
}

// The hand's MJCF: palm, two fingers wrapping the object, a thumb, the forearm. Hand frame:
// x toward the object, z along it; the object's near surface is `reach` ahead.
void WriteHand(std::ostream& out, double object_radius) {
  const double r = object_radius;
  out << "    <body name=\"hand\" mocap=\"true\">\n"
      << "      <geom name=\"palm\" type=\"box\" size=\"0.012 0.042 0.048\" "
         "material=\"hand_mat\"/>\n";
  for (int i = 0; i < 2; ++i) {
    const double z = 0.012 - 0.024 * i;
    out << "      <geom name=\"finger" << i
        << "\" type=\"capsule\" size=\"0.009\" fromto=\"0.01 0.04 " << z << " " << r + 0.02 << " "
        << r + 0.02 << " " << z << "\" material=\"hand_mat\"/>\n";
  }
  out << "      <geom name=\"thumb\" type=\"capsule\" size=\"0.01\" fromto=\"0.01 -0.04 0 "
      << r + 0.01 << " " << -(r + 0.02) << " 0\" material=\"hand_mat\"/>\n"
      << "      <geom name=\"forearm\" type=\"capsule\" size=\"0.032\" fromto=\"-0.03 0 -0.02 "
         "-0.3 0 0.08\" material=\"hand_mat\"/>\n"
      << "    </body>\n";
}

struct CameraPath {
  Vector3d target = Vector3d::Zero(), base = Vector3d::Zero();
  Vector3d sway_a = Vector3d::Zero(), sway_b = Vector3d::Zero();  // [m] along right and up
  double phase_a = 0, phase_b = 0;
  bool moving = true;

  // X_W of the camera in MuJoCo's axes (x right, y up, looking along −z).
  core::SE3 At(double t) const {
    Vector3d eye = base;
    if (moving) {
      eye += sway_a * std::sin(2 * kPi * 0.15 * t + phase_a) +
             sway_b * std::sin(2 * kPi * 0.23 * t + phase_b);
    }
    const Vector3d forward = (target - eye).normalized();
    const Vector3d right = forward.cross(Vector3d::UnitZ()).normalized();
    const Vector3d up = right.cross(forward);
    Matrix3d R;
    R << right, up, -forward;
    return core::SE3(core::SO3::FromMatrix(R), eye);
  }
};

// X_W of the camera in OpenCV's axes (x right, y down, looking along +z).
core::SE3 CameraPoseFromGl(const core::SE3& X_W_gl) {
  return perception::CameraPoseFromOpenGl(X_W_gl);
}

CameraPath PlaceCamera(const skill::DemoMotion& m, const RecordOptions& o, std::mt19937_64& rng) {
  auto U = [&](double a, double b) { return std::uniform_real_distribution<>(a, b)(rng); };
  std::vector<Vector3d> interest;
  for (int i = 0; i <= 20; ++i) interest.push_back(m.pose(m.end * i / 20.0).translation());
  const perception::TrackEntity* board = nullptr;
  Vector3d goal = interest.back();
  for (const perception::TrackEntity& e : m.entities) {
    if (e.class_name == "table") continue;
    if (e.class_name == "board") board = &e;
    goal = e.pose.translation();
    interest.push_back(e.pose.translation());
    // A board is large: framing all of it would put the small eraser too far for stereo (at
    // 1.6 m a quarter pixel of disparity is 1.2 cm of depth); its middle half is enough to
    // register its plane and where on it the strokes are.
    const double extent = e.class_name == "board" ? 0.25 : 0.5;
    for (int corner = 0; corner < 8; ++corner) {
      const Vector3d s((corner & 1 ? extent : -extent) * e.size.x(),
                       (corner & 2 ? extent : -extent) * e.size.y(),
                       (corner & 4 ? 0.5 : -0.5) * e.size.z());
      interest.push_back(e.pose * s);
    }
  }
  Vector3d lo = interest.front(), hi = interest.front();
  for (const Vector3d& p : interest) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  CameraPath path;
  path.target = 0.5 * (lo + hi);
  double azimuth;
  if (board) {
    const Vector3d n = board->pose.rotation().matrix().col(2);
    azimuth =
        std::atan2(n.y(), n.x()) + (U(0, 1) < 0.5 ? 1 : -1) * U(0.6, 0.95);  // oblique: a hand
    // pressing the eraser on the board hides its back from straight ahead
  } else {
    const Vector3d across = goal - interest.front();
    azimuth =
        std::atan2(across.y(), across.x()) + (U(0, 1) < 0.5 ? 0.5 : -0.5) * kPi + U(-0.45, 0.45);
  }
  const double elevation = U(0.55, 0.8);
  const Vector3d direction(std::cos(elevation) * std::cos(azimuth),
                           std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  // The nearest distance at which every point of interest projects inside the image with a 6 %
  // margin (bisection; the bounding sphere alone frames far too loosely).
  const double fy = 0.5 * o.height / std::tan(0.5 * o.fovy_deg * kPi / 180);
  auto fits = [&](double distance) {
    CameraPath trial = path;
    trial.base = path.target + distance * direction;
    trial.moving = false;
    const core::SE3 X_CW = CameraPoseFromGl(trial.At(0)).Inverse();
    for (const Vector3d& p : interest) {
      const Vector3d q = X_CW * p;
      if (q.z() < 0.2) return false;
      // Inside both images: the right camera sits `baseline` along the left one's x.
      const double u_left = fy * q.x() / q.z(), u_right = fy * (q.x() - o.baseline) / q.z();
      const double v = fy * q.y() / q.z();
      if (std::max(std::abs(u_left), std::abs(u_right)) > 0.44 * o.width ||
          std::abs(v) > 0.44 * o.height) {
        return false;
      }
    }
    return true;
  };
  double near = 0.4, far = 8.0;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (near + far);
    (fits(mid) ? far : near) = mid;
  }
  path.base = path.target + far * direction;
  path.moving = o.moving_camera;
  const core::SE3 X = path.At(0);
  path.sway_a = X.rotation().matrix().col(0) * 0.03;
  path.sway_b = X.rotation().matrix().col(1) * 0.02;
  path.phase_a = U(0, 2 * kPi);
  path.phase_b = U(0, 2 * kPi);
  return path;
}

void SetMocap(const mjModel* m, mjData* d, int body, const core::SE3& X) {
  const int id = m->body_mocapid[body];
  const Eigen::Quaterniond q = X.rotation().ToQuaternion();
  for (int i = 0; i < 3; ++i) d->mocap_pos[3 * id + i] = X.translation()[i];
  d->mocap_quat[4 * id + 0] = q.w();
  d->mocap_quat[4 * id + 1] = q.x();
  d->mocap_quat[4 * id + 2] = q.y();
  d->mocap_quat[4 * id + 3] = q.z();
}

using Mask = Image<std::uint8_t>;

// One step of binary erosion (grow = false) or dilation with a 3 × 3 square.
Mask Morph(const Mask& in, bool grow) {
  Mask out(in.width, in.height, 1);
  for (int v = 0; v < in.height; ++v) {
    for (int u = 0; u < in.width; ++u) {
      bool any = false, all = true;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int x = std::clamp(u + du, 0, in.width - 1),
                    y = std::clamp(v + dv, 0, in.height - 1);
          const bool set = in.at(x, y) != 0;
          any = any || set;
          all = all && set;
        }
      }
      out.at(u, v) = (grow ? any : all) ? 255 : 0;
    }
  }
  return out;
}

// Gaussian image noise: each 64-bit draw picks four values from a table of 4096 samples.
void AddNoise(RgbImage* image, double sigma, std::mt19937_64& rng) {
  if (sigma <= 0) return;
  std::array<int, 4096> table;
  std::normal_distribution<> noise(0, sigma);
  for (int& v : table) v = static_cast<int>(std::lround(noise(rng)));
  std::uint64_t bits = 0;
  for (std::size_t i = 0; i < image->data.size(); ++i) {
    if (i % 4 == 0) bits = rng();
    const int value = image->data[i] + table[bits & 4095];
    bits >>= 16;
    image->data[i] = static_cast<std::uint8_t>(std::clamp(value, 0, 255));
  }
}

void CheckOptions(const RecordOptions& o) {
  SAKI_THROW_UNLESS(
      o.width >= 64 && o.height >= 48 && o.width <= 4096 && o.height <= 4096,
      core::Format("record-demo: image size %dx%d outside 64x48 to 4096x4096", o.width, o.height));
  SAKI_THROW_UNLESS(o.rate > 0 && o.rate <= 240,
                    core::Format("record-demo: rate %g Hz outside (0, 240]", o.rate));
  SAKI_THROW_UNLESS(o.fovy_deg > 10 && o.fovy_deg < 120,
                    core::Format("record-demo: fovy %g degrees outside (10, 120)", o.fovy_deg));
  SAKI_THROW_UNLESS(o.baseline > 0.01 && o.baseline < 1,
                    core::Format("record-demo: baseline %g m outside (0.01, 1)", o.baseline));
  SAKI_THROW_UNLESS(o.mask_drop_rate >= 0 && o.mask_drop_rate < 0.5 && o.pixel_noise >= 0,
                    "record-demo: mask drop rate must be in [0, 0.5) and pixel noise >= 0");
}

// MuJoCo's cameras are ideal pinholes with square pixels, the principal point at the centre.
perception::StereoCalibration TrueCalibration(const RecordOptions& o) {
  perception::StereoCalibration cal;
  cal.format = perception::kStereoCalibrationFormat;
  cal.width = o.width;
  cal.height = o.height;
  cal.fy = 0.5 * o.height / std::tan(0.5 * o.fovy_deg * kPi / 180);
  cal.fx = cal.fy;
  cal.cx = 0.5 * o.width - 0.5;
  cal.cy = 0.5 * o.height - 0.5;
  cal.baseline = o.baseline;
  return cal;
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

}  // namespace

int RecordCalibrationPairs(const fs::path& dir, std::uint64_t seed, int columns, int rows,
                           double square, int pairs, const RecordOptions& o) {
  CheckOptions(o);
  SAKI_THROW_UNLESS(columns >= 2 && rows >= 2 && square > 0 && pairs > 0,
                    "record-calibration: the board needs >= 2 x 2 inner corners, a positive "
                    "square size and at least one pair");
  fs::create_directories(dir);
  std::ostringstream xml;
  xml << "<!-- saki record-calibration: written by sim::RecordCalibrationPairs -->\n"
      << "<mujoco model=\"calibration\">\n  <visual><global offwidth=\"" << o.width
      << "\" offheight=\"" << o.height << "\"/><headlight ambient=\"0.6 0.6 0.6\" "
      << "diffuse=\"0.4 0.4 0.4\"/></visual>\n  <worldbody>\n"
      << "    <geom type=\"plane\" size=\"20 20 0.1\" pos=\"0 0 -4\" rgba=\"0.4 0.4 0.45 1\"/>\n"
      << "    <body name=\"board\" mocap=\"true\">\n"
      << "      <geom type=\"box\" size=\"" << 0.5 * (columns + 3) * square << " "
      << 0.5 * (rows + 3) * square << " 0.002\" pos=\"0 0 -0.003\" rgba=\"0.95 0.95 0.95 1\"/>\n";
  for (int i = 0; i <= columns; ++i) {
    for (int j = 0; j <= rows; ++j) {
      if ((i + j) % 2) continue;  // white: the backing shows through
      xml << "      <geom type=\"box\" size=\"" << 0.5 * square << " " << 0.5 * square
          << " 0.001\" pos=\"" << (i - 0.5 * columns) * square << " " << (j - 0.5 * rows) * square
          << " 0\" rgba=\"0.05 0.05 0.05 1\"/>\n";
    }
  }
  xml << "    </body>\n    <body name=\"stereo_rig\" mocap=\"true\">\n"
      << "      <camera name=\"left\" pos=\"0 0 0\" fovy=\"" << o.fovy_deg << "\"/>\n"
      << "      <camera name=\"right\" pos=\"" << o.baseline << " 0 0\" fovy=\"" << o.fovy_deg
      << "\"/>\n    </body>\n  </worldbody>\n</mujoco>\n";
  const fs::path scene_file = dir / "calibration_scene.xml";
  std::ofstream(scene_file) << xml.str();
  char error[1000] = "";
  std::unique_ptr<mjModel, ModelDeleter> model(
      mj_loadXML(scene_file.string().c_str(), nullptr, error, sizeof(error)));
  SAKI_THROW_UNLESS(model,
                    "record-calibration: MuJoCo rejected " + scene_file.string() + ": " + error);
  mjModel* m = model.get();
  std::unique_ptr<mjData, ModelDeleter> data(mj_makeData(m));
  const int board = mj_name2id(m, mjOBJ_BODY, "board");
  const int rig = mj_name2id(m, mjOBJ_BODY, "stereo_rig");
  const int left_cam = mj_name2id(m, mjOBJ_CAMERA, "left");
  const int right_cam = mj_name2id(m, mjOBJ_CAMERA, "right");
  // The rig at the origin in MuJoCo's camera axes: looking along −z, y up.
  SetMocap(m, data.get(), rig, core::SE3());
  std::mt19937_64 rng(seed * 7001 + 5);
  auto U = [&](double a, double b) { return std::uniform_real_distribution<>(a, b)(rng); };
  Renderer renderer(m, o.width, o.height);
  RgbImage left, right;
  const double tan_y = std::tan(0.5 * o.fovy_deg * kPi / 180), tan_x = tan_y * o.width / o.height;
  for (int k = 0; k < pairs; ++k) {
    // In front of the pair, within the middle of both views, facing the cameras within ±35°.
    const double depth = U(0.5, 1.1);
    const Vector3d centre(0.5 * o.baseline + U(-0.35, 0.35) * tan_x * depth,
                          U(-0.35, 0.35) * tan_y * depth, -depth);
    const Matrix3d R = (Eigen::AngleAxisd(U(-0.6, 0.6), Vector3d::UnitX()) *
                        Eigen::AngleAxisd(U(-0.6, 0.6), Vector3d::UnitY()) *
                        Eigen::AngleAxisd(U(-0.4, 0.4), Vector3d::UnitZ()))
                           .toRotationMatrix();
    SetMocap(m, data.get(), board, core::SE3(core::SO3::FromMatrix(R), centre));
    mj_forward(m, data.get());
    renderer.Render(data.get(), left_cam, &left, nullptr, nullptr);
    renderer.Render(data.get(), right_cam, &right, nullptr, nullptr);
    AddNoise(&left, o.pixel_noise, rng);
    AddNoise(&right, o.pixel_noise, rng);
    WritePng(dir / core::Format("left_%02d.png", k), left);
    WritePng(dir / core::Format("right_%02d.png", k), right);
  }
  perception::SaveStereoCalibration(dir / "true_calibration.json", TrueCalibration(o));
  return pairs;
}

RecordSummary RecordDemo(const std::string& task, std::uint64_t seed, const fs::path& dir,
                         const RecordOptions& o) {
  CheckOptions(o);
  const auto wall_start = std::chrono::steady_clock::now();
  const skill::DemoMotion motion = skill::GenerateDemoMotion(task, seed);
  std::mt19937_64 rng(seed * 104729 + 17);
  const CameraPath camera = PlaceCamera(motion, o, rng);
  TaskObject object = ManipulatedObject(motion);
  object.pose = motion.pose(0);
  const Grip grip = ChooseGrip(motion, object, camera.At(0).translation(), rng);
  std::vector<TaskObject> statics;
  for (const perception::TrackEntity& e : motion.entities) statics.push_back(StaticEntity(e));

  // --- the folder: new, empty, or an earlier recording (replaced whole, so no stale frame stays)
  if (fs::exists(dir) && !fs::is_empty(dir)) {
    std::string first_line;
    std::ifstream scene_in(dir / "scene.xml");
    std::getline(scene_in >> std::ws, first_line);
    SAKI_THROW_UNLESS(first_line.starts_with("<!-- saki record-demo"),
                      dir.string() +
                          " exists and is not a recording of record-demo; refusing to "
                          "write into it");
    for (const char* sub : {"frames", "masks", "hand_masks", "disparity"})
      fs::remove_all(dir / sub);
    for (const char* file :
         {"scene.xml", "calibration.json", "camera_poses.jsonl", "ground_truth.track.json"}) {
      fs::remove(dir / file);
    }
  }
  // --- the scene
  fs::create_directories(dir);
  std::ostringstream xml;
  xml << "<!-- saki record-demo --task " << task << " --seed " << seed
      << ": written by sim::RecordDemo -->\n<mujoco model=\"demo_" << task << "_" << seed << "\">\n"
      << "  <visual><global offwidth=\"" << o.width << "\" offheight=\"" << o.height
      << "\"/><quality shadowsize=\"1024\"/></visual>\n  <asset>\n"
      << "    <texture name=\"floor_tex\" type=\"2d\" builtin=\"checker\" rgb1=\"0.55 0.55 0.52\" "
         "rgb2=\"0.35 0.35 0.33\" width=\"512\" height=\"512\" mark=\"random\" random=\"0.05\" "
         "markrgb=\"0.8 0.8 0.8\"/>\n"
      << "    <material name=\"floor_mat\" texture=\"floor_tex\" texrepeat=\"8 8\"/>\n"
      << "    <texture name=\"wall_tex\" type=\"2d\" builtin=\"flat\" rgb1=\"0.8 0.78 0.72\" "
         "width=\"256\" height=\"256\" mark=\"random\" random=\"0.1\" markrgb=\"0.6 0.58 0.52\"/>\n"
      << "    <material name=\"wall_mat\" texture=\"wall_tex\" texrepeat=\"6 6\"/>\n"
      << "    <texture name=\"hand_tex\" type=\"2d\" builtin=\"flat\" rgb1=\"0.87 0.68 0.55\" "
         "width=\"64\" height=\"64\" mark=\"random\" random=\"0.2\" markrgb=\"0.7 0.5 0.4\"/>\n"
      << "    <material name=\"hand_mat\" texture=\"hand_tex\" texrepeat=\"3 3\"/>\n";
  WriteObjectMaterial(xml, object);
  for (const TaskObject& s : statics) WriteObjectMaterial(xml, s);
  xml << "  </asset>\n  <worldbody>\n"
      << "    <light name=\"sun\" pos=\"2 -2 4\" dir=\"-0.4 0.4 -1\" directional=\"true\" "
         "diffuse=\"0.6 0.6 0.6\"/>\n"
      << "    <light name=\"fill\" pos=\"-2 2 3\" dir=\"0.4 -0.4 -1\" directional=\"true\" "
         "diffuse=\"0.35 0.35 0.35\" castshadow=\"false\"/>\n"
      << "    <geom name=\"floor\" type=\"plane\" size=\"20 20 0.1\" material=\"floor_mat\"/>\n";
  for (const TaskObject& s : statics) {
    WriteObject(xml, s);
    if (s.class_name == "board") {  // the wall it hangs on, 1 cm behind it
      const Matrix3d R = s.pose.rotation().matrix();
      const Vector3d centre = s.pose.translation() - R.col(2) * (0.5 * s.geometry.size[2] + 0.02);
      xml << "    <body name=\"wall\" " << PoseAttributes(core::SE3(s.pose.rotation(), centre))
          << "><geom type=\"box\" size=\"3 2 0.01\" material=\"wall_mat\"/></body>\n";
    }
  }
  WriteObject(xml, object);
  WriteHand(
      xml, object.class_name == "eraser" ? 0.5 * object.geometry.size[1] : object.geometry.size[0]);
  xml << "    <body name=\"stereo_rig\" mocap=\"true\">\n"
      << "      <camera name=\"left\" pos=\"0 0 0\" fovy=\"" << o.fovy_deg << "\"/>\n"
      << "      <camera name=\"right\" pos=\"" << o.baseline << " 0 0\" fovy=\"" << o.fovy_deg
      << "\"/>\n    </body>\n  </worldbody>\n</mujoco>\n";
  const fs::path scene_file = dir / "scene.xml";
  std::ofstream(scene_file) << xml.str();
  char error[1000] = "";
  mjModel* m = mj_loadXML(scene_file.string().c_str(), nullptr, error, sizeof(error));
  SAKI_THROW_UNLESS(m, "record-demo: MuJoCo rejected " + scene_file.string() + ": " + error);
  std::unique_ptr<mjModel, void (*)(mjModel*)> model(m, mj_deleteModel);
  std::unique_ptr<mjData, void (*)(mjData*)> data(mj_makeData(m), mj_deleteData);
  mjData* d = data.get();
  const int object_body = mj_name2id(m, mjOBJ_BODY, object.body.c_str());
  const int hand_body = mj_name2id(m, mjOBJ_BODY, "hand");
  const int rig_body = mj_name2id(m, mjOBJ_BODY, "stereo_rig");
  const int left_cam = mj_name2id(m, mjOBJ_CAMERA, "left");
  const int right_cam = mj_name2id(m, mjOBJ_CAMERA, "right");
  std::vector<std::pair<std::string, int>> masked = {{object.body, object_body}};
  for (const TaskObject& s : statics)
    masked.push_back({s.body, mj_name2id(m, mjOBJ_BODY, s.body.c_str())});

  perception::SaveStereoCalibration(dir / "calibration.json", TrueCalibration(o));

  // --- the hand's path: reach, carry, let go and withdraw
  const double reach_end = std::max(0.05, motion.truth.attach - 0.2);
  const double reach_start = std::max(0.0, reach_end - 0.8);
  const core::SE3 X_WH_grasp = motion.pose(motion.truth.attach) * grip.X_OH;
  const core::SE3 X_WH_release = motion.pose(motion.held_until) * grip.X_OH;
  const Vector3d retreat = grip.away_W * 0.25 + Vector3d(0, 0, 0.12);
  auto hand_pose = [&](double t) {
    if (t < motion.truth.attach) {
      const double s = MinJerk((t - reach_start) / (reach_end - reach_start));
      return core::SE3(X_WH_grasp.rotation(), X_WH_grasp.translation() + (1 - s) * retreat);
    }
    if (t <= motion.held_until) return motion.pose(t) * grip.X_OH;
    const double s = MinJerk((t - motion.held_until) / 0.7);
    return core::SE3(X_WH_release.rotation(), X_WH_release.translation() + s * retreat);
  };

  for (const char* sub : {"frames", "hand_masks"}) fs::create_directories(dir / sub);
  if (o.true_disparity) fs::create_directories(dir / "disparity");
  const perception::StereoCalibration calibration = TrueCalibration(o);
  for (const auto& [id, body] : masked) fs::create_directories(dir / "masks" / id);
  Renderer renderer(m, o.width, o.height);
  RecordSummary summary;
  summary.object_id = object.body;
  for (const auto& [id, body] : masked) summary.mask_ids.push_back(id);
  std::vector<perception::CameraPose> poses;
  perception::ObjectTrack truth;
  truth.format = perception::kTrackFormat;
  truth.object_id = motion.object_id;
  truth.object_class = motion.object_class;
  truth.object_axis = Vector3d::UnitZ();
  truth.source = core::Format("saki record-demo --task %s --seed %llu (ground truth)", task.c_str(),
                              static_cast<unsigned long long>(seed));
  truth.entities = motion.entities;
  std::uniform_real_distribution<> unit(0, 1);
  RgbImage left, right;
  SegmentationImage seg;
  DepthImage depth;
  for (int k = 0; k / o.rate <= motion.end + 1e-9; ++k) {
    const double t = k / o.rate;
    const core::SE3 X_WO = motion.pose(t);
    const core::SE3 X_W_gl = camera.At(t);
    SetMocap(m, d, object_body, X_WO);
    SetMocap(m, d, hand_body, hand_pose(t));
    SetMocap(m, d, rig_body, X_W_gl);
    mj_forward(m, d);
    renderer.Render(d, left_cam, &left, o.true_disparity ? &depth : nullptr, &seg);
    renderer.Render(d, right_cam, &right, nullptr, nullptr);
    AddNoise(&left, o.pixel_noise, rng);
    AddNoise(&right, o.pixel_noise, rng);
    const std::string stem = perception::FrameStem(k);
    WritePng(dir / "frames" / (stem + "_left.png"), left);
    WritePng(dir / "frames" / (stem + "_right.png"), right);
    if (o.true_disparity) {
      perception::DisparityMap disparity(o.width, o.height);  // +inf: nothing hit
      for (int v = 0; v < o.height; ++v) {
        for (int u = 0; u < o.width; ++u) {
          const float z = depth.at(u, v);
          if (z > 0) {
            disparity.at(u, v) = static_cast<float>(calibration.fx * calibration.baseline / z);
          }
        }
      }
      perception::WritePfm(dir / "disparity" / (stem + ".pfm"), disparity);
    }
    Mask hand(o.width, o.height, 1);
    for (std::size_t i = 0; i < seg.data.size(); ++i)
      hand.data[i] = seg.data[i] == hand_body ? 255 : 0;
    WriteMaskPng(dir / "hand_masks" / (stem + ".png"), hand);
    for (const auto& [id, body] : masked) {
      if (unit(rng) < o.mask_drop_rate) {
        ++summary.dropped_masks;
        continue;
      }
      Mask mask(o.width, o.height, 1);
      for (std::size_t i = 0; i < seg.data.size(); ++i)
        mask.data[i] = seg.data[i] == body ? 255 : 0;
      // A tracker's boundary error: shrink 1 px, grow 1 or 2 px, or exact.
      const double r = unit(rng);
      if (r < 0.25) {
        mask = Morph(mask, false);
      } else if (r < 0.6) {
        mask = Morph(mask, true);
        if (r < 0.35) mask = Morph(mask, true);
      }
      WriteMaskPng(dir / "masks" / id / (stem + ".png"), mask);
    }
    poses.push_back({k, t, perception::CameraPoseFromOpenGl(X_W_gl)});
    perception::TrackFrame f;
    f.t = t;
    f.position = X_WO.translation();
    f.rotation = motion.rotation;
    Eigen::Quaterniond q = X_WO.rotation().ToQuaternion();
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    f.axis = q * Vector3d::UnitZ();
    if (motion.rotation == perception::RotationObserved::kFull) f.orientation = q;
    truth.frames.push_back(f);
    ++summary.frames;
  }
  perception::WriteCameraPoses(dir / "camera_poses.jsonl", poses);
  perception::SaveTrack(dir / "ground_truth.track.json", truth);
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return summary;
}

}  // namespace saki::sim

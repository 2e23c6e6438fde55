#include "robot/model.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <sstream>

#include "core/error.h"

namespace saki::robot {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::vector<std::string> SplitWords(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

Matrix3d QuatToMatrix(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}
Vector3d Vec(const mjtNum* v) { return Vector3d(v[0], v[1], v[2]); }

// Reads the <custom> entries that describe the robot, with errors naming the model and the entry.
class CustomReader {
 public:
  CustomReader(const mjModel& m, const std::string& source) : m_(m), source_(source) {}

  std::optional<std::string> FindText(const std::string& name) const {
    const int id = mj_name2id(&m_, mjOBJ_TEXT, name.c_str());
    if (id < 0) return std::nullopt;
    // text_size counts the terminating zero.
    return std::string(m_.text_data + m_.text_adr[id]);
  }
  std::vector<std::string> Words(const std::string& name, std::size_t expected = 0) const {
    const auto text = FindText(name);
    if (!text) Fail("missing <custom><text name=\"" + name + "\" .../>");
    auto words = SplitWords(*text);
    if (words.empty() || (expected != 0 && words.size() != expected)) {
      Fail("<custom> text \"" + name + "\" must list " +
           (expected ? std::to_string(expected) : std::string("one or more")) + " names, has \"" +
           *text + "\"");
    }
    return words;
  }
  Eigen::VectorXd Numbers(const std::string& name, int expected) const {
    const int id = mj_name2id(&m_, mjOBJ_NUMERIC, name.c_str());
    if (id < 0) Fail("missing <custom><numeric name=\"" + name + "\" .../>");
    if (m_.numeric_size[id] != expected) {
      Fail("<custom> numeric \"" + name + "\" must have " + std::to_string(expected) +
           " values, has " + std::to_string(m_.numeric_size[id]));
    }
    Eigen::VectorXd v(expected);
    for (int i = 0; i < expected; ++i) {
      v[i] = m_.numeric_data[m_.numeric_adr[id] + i];
      if (!std::isfinite(v[i])) Fail("<custom> numeric \"" + name + "\" is not finite");
    }
    return v;
  }
  bool HasNumeric(const std::string& name) const {
    return mj_name2id(&m_, mjOBJ_NUMERIC, name.c_str()) >= 0;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(source_ + ": robot description: " + what);
  }

 private:
  const mjModel& m_;
  const std::string& source_;
};

const char* KindName(FrameKind kind) {
  switch (kind) {
    case FrameKind::kBody:
      return "body";
    case FrameKind::kSite:
      return "site";
    case FrameKind::kCamera:
      return "camera";
    case FrameKind::kGeom:
      return "geom";
  }
  return "?";
}

// R ← R · Rot(axis, angle) for an axis along a coordinate axis; 12 multiplications.
inline void RotateAboutX(Matrix3d& R, double c, double s) {
  const Vector3d y = R.col(1), z = R.col(2);
  R.col(1) = c * y + s * z;
  R.col(2) = c * z - s * y;
}
inline void RotateAboutY(Matrix3d& R, double c, double s) {
  const Vector3d x = R.col(0), z = R.col(2);
  R.col(0) = c * x - s * z;
  R.col(2) = s * x + c * z;
}
inline void RotateAboutZ(Matrix3d& R, double c, double s) {
  const Vector3d x = R.col(0), y = R.col(1);
  R.col(0) = c * x + s * y;
  R.col(1) = c * y - s * x;
}

}  // namespace

Model Model::LoadMjcf(const std::filesystem::path& file) {
  char error[1024] = "";
  mjModel* m = mj_loadXML(file.string().c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) {
    throw Error(file.string() + ": MuJoCo could not load the model: " + error);
  }
  try {
    Model model = FromMjModel(*m, file.string());
    mj_deleteModel(m);
    return model;
  } catch (...) {
    mj_deleteModel(m);
    throw;
  }
}

Model Model::FromMjModel(const mjModel& m, std::string source) {
  Model model;
  model.source_ = std::move(source);
  const CustomReader custom(m, model.source_);

  // --- configuration: base joints, then each arm's joints --------------------------------------
  std::vector<int> z_of_joint(m.njnt, -1);
  auto add_joint = [&](const std::string& name, std::optional<int> required_type) {
    const int j = mj_name2id(&m, mjOBJ_JOINT, name.c_str());
    if (j < 0) custom.Fail("joint \"" + name + "\" does not exist");
    const int type = m.jnt_type[j];
    if (type != mjJNT_HINGE && type != mjJNT_SLIDE) {
      custom.Fail("joint \"" + name + "\" must be a hinge or slide joint");
    }
    if (required_type && type != *required_type) {
      custom.Fail("joint \"" + name + "\" must be a " +
                  (*required_type == mjJNT_HINGE ? "hinge" : "slide") + " joint");
    }
    if (z_of_joint[j] >= 0) custom.Fail("joint \"" + name + "\" is listed twice");
    z_of_joint[j] = model.nz();
    model.config_names_.push_back(name);
    return j;
  };
  const auto base_names = custom.Words("saki:base:joints", 3);
  add_joint(base_names[0], mjJNT_SLIDE);
  add_joint(base_names[1], mjJNT_SLIDE);
  add_joint(base_names[2], mjJNT_HINGE);
  const auto arm_names = custom.Words("saki:arms");
  for (const std::string& arm_name : arm_names) {
    ArmDescription arm;
    arm.name = arm_name;
    arm.first_index = model.nz();
    arm.joint_names = custom.Words("saki:arm:" + arm_name + ":joints");
    for (const std::string& j : arm.joint_names) add_joint(j, std::nullopt);
    model.arms_.push_back(std::move(arm));
  }

  // --- limits
  // -------------------------------------------------------------------------------------
  const int nz = model.nz();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  model.lower_ = Eigen::VectorXd::Constant(nz, -kInf);
  model.upper_ = Eigen::VectorXd::Constant(nz, kInf);
  model.max_velocity_.resize(nz);
  model.max_acceleration_.resize(nz);
  for (int j = 0; j < m.njnt; ++j) {
    const int i = z_of_joint[j];
    if (i < 0 || !m.jnt_limited[j]) continue;
    model.lower_[i] = m.jnt_range[2 * j];
    model.upper_[i] = m.jnt_range[2 * j + 1];
  }
  model.max_velocity_.head<3>() = custom.Numbers("saki:base:max_velocity", 3);
  model.max_acceleration_.head<3>() = custom.Numbers("saki:base:max_acceleration", 3);
  for (ArmDescription& arm : model.arms_) {
    const std::string prefix = "saki:arm:" + arm.name + ":";
    model.max_velocity_.segment(arm.first_index, arm.dof()) =
        custom.Numbers(prefix + "max_velocity", arm.dof());
    model.max_acceleration_.segment(arm.first_index, arm.dof()) =
        custom.Numbers(prefix + "max_acceleration", arm.dof());
    arm.home = custom.Numbers(prefix + "home", arm.dof());
    arm.stow =
        custom.HasNumeric(prefix + "stow") ? custom.Numbers(prefix + "stow", arm.dof()) : arm.home;
    for (const auto& [entry, posture] : {std::pair{"home", &arm.home}, {"stow", &arm.stow}}) {
      for (int k = 0; k < arm.dof(); ++k) {
        const int i = arm.first_index + k;
        if ((*posture)[k] < model.lower_[i] || (*posture)[k] > model.upper_[i]) {
          custom.Fail(prefix + entry + ": joint \"" + arm.joint_names[k] + "\" value " +
                      std::to_string((*posture)[k]) + " is outside its range");
        }
      }
    }
  }
  for (int i = 0; i < nz; ++i) {
    if (!(model.max_velocity_[i] > 0) || !(model.max_acceleration_[i] > 0)) {
      custom.Fail("velocity and acceleration limits must be positive (joint \"" +
                  model.config_names_[i] + "\")");
    }
  }

  // --- frames
  // ------------------------------------------------------------------------------------- Builds
  // the chain of steps from the world to body `body`, then the element's own offset.
  auto make_frame = [&](std::string name, FrameKind kind, int body, const Matrix3d& R_elem,
                        const Vector3d& p_elem) {
    Frame frame;
    frame.name = std::move(name);
    frame.kind = kind;
    std::vector<int> chain;
    for (int b = body; b > 0; b = m.body_parentid[b]) chain.push_back(b);
    std::reverse(chain.begin(), chain.end());
    Matrix3d R_acc = Matrix3d::Identity();
    Vector3d p_acc = Vector3d::Zero();
    for (int b : chain) {
      if (m.body_mocapid[b] >= 0) {
        frame.refusal = "moves with mocap body \"" + std::string(mj_id2name(&m, mjOBJ_BODY, b)) +
                        "\", which is not part of the whole-body configuration";
      }
      p_acc += R_acc * Vec(m.body_pos + 3 * b);
      R_acc = R_acc * QuatToMatrix(m.body_quat + 4 * b);
      for (int k = 0; k < m.body_jntnum[b]; ++k) {
        const int j = m.body_jntadr[b] + k;
        const int i = z_of_joint[j];
        if (i < 0) {
          const char* jname = mj_id2name(&m, mjOBJ_JOINT, j);
          frame.refusal = "moves with joint \"" + std::string(jname ? jname : "(unnamed)") +
                          "\", which is not part of the whole-body configuration";
          continue;
        }
        Step step;
        step.R_offset = R_acc;
        step.p_offset = p_acc;
        step.has_offset = !(R_acc.isIdentity(0.0) && p_acc.isZero(0.0));
        step.joint = m.jnt_type[j] == mjJNT_HINGE ? JointKind::kHinge : JointKind::kSlide;
        step.axis = Vec(m.jnt_axis + 3 * j).normalized();
        // Coordinate axes (either sign) take the fast path; the sign flips the angle.
        step.axis_kind = AxisKind::kGeneral;
        for (int a = 0; a < 3; ++a) {
          if (std::abs(std::abs(step.axis[a]) - 1.0) == 0.0) {
            step.axis_kind = static_cast<AxisKind>(a);
            step.axis_sign = step.axis[a];
          }
        }
        step.anchor = Vec(m.jnt_pos + 3 * j);
        step.anchor_is_origin = step.anchor.isZero(0.0);
        step.z_index = i;
        step.q0 = m.qpos0[m.jnt_qposadr[j]];
        frame.steps.push_back(step);
        frame.dofs.push_back(i);
        R_acc.setIdentity();
        p_acc.setZero();
      }
    }
    if (static_cast<int>(frame.steps.size()) > kMaxChainJoints) {
      frame.refusal = "its chain has " + std::to_string(frame.steps.size()) +
                      " joints, more than the supported " + std::to_string(kMaxChainJoints);
    }
    frame.p_tail = p_acc + R_acc * p_elem;
    frame.R_tail = R_acc * R_elem;
    model.frames_.push_back(std::move(frame));
  };
  auto name_of = [&](mjtObj type, int id) -> std::string {
    const char* n = mj_id2name(&m, type, id);
    return n ? n : "";
  };
  for (int b = 1; b < m.nbody; ++b) {
    make_frame(name_of(mjOBJ_BODY, b), FrameKind::kBody, b, Matrix3d::Identity(), Vector3d::Zero());
  }
  for (int s = 0; s < m.nsite; ++s) {
    make_frame(name_of(mjOBJ_SITE, s), FrameKind::kSite, m.site_bodyid[s],
               QuatToMatrix(m.site_quat + 4 * s), Vec(m.site_pos + 3 * s));
  }
  for (int g = 0; g < m.ngeom; ++g) {
    make_frame(name_of(mjOBJ_GEOM, g), FrameKind::kGeom, m.geom_bodyid[g],
               QuatToMatrix(m.geom_quat + 4 * g), Vec(m.geom_pos + 3 * g));
  }
  // Collision geometry: colliding geoms on bodies that move with z (frames of bodies 1.. come
  // first, in body order).
  // A geom whose body slides on one limited joint outside z (a finger) against a parent that
  // moves with z is given in the parent's frame with its travel.
  auto slides_on_parent = [&](int b) {
    const int parent = m.body_parentid[b];
    if (parent <= 0 || m.body_jntnum[b] != 1 || m.body_mocapid[b] >= 0) return false;
    const int j = m.body_jntadr[b];
    if (m.jnt_type[j] != mjJNT_SLIDE || !m.jnt_limited[j] || z_of_joint[j] >= 0) return false;
    const Frame& p = model.frames_[parent - 1];
    return p.refusal.empty() && !p.dofs.empty();
  };
  for (int g = 0; g < m.ngeom; ++g) {
    if (m.geom_contype[g] == 0 && m.geom_conaffinity[g] == 0) continue;
    const int b = m.geom_bodyid[g];
    if (b <= 0) continue;
    const Frame& own = model.frames_[b - 1];
    const bool sliding = !own.refusal.empty() && slides_on_parent(b);
    if ((!own.refusal.empty() && !sliding) || (!sliding && own.dofs.empty())) continue;
    const int host = sliding ? m.body_parentid[b] : b;
    const Frame& body = model.frames_[host - 1];
    CollisionGeom c;
    c.geom = g;
    c.body = FrameIndex{host - 1};
    c.body_name = body.name;
    c.name = name_of(mjOBJ_GEOM, g);
    if (c.name.empty()) c.name = own.name + "#" + std::to_string(g);
    c.X_BG = core::SE3(core::SO3::FromMatrix(QuatToMatrix(m.geom_quat + 4 * g), 1e-5),
                       Vec(m.geom_pos + 3 * g));
    if (sliding) {
      const int j = m.body_jntadr[b];
      const core::SE3 X_HB(core::SO3::FromMatrix(QuatToMatrix(m.body_quat + 4 * b), 1e-5),
                           Vec(m.body_pos + 3 * b));
      c.X_BG = X_HB * c.X_BG;
      c.slide_joint = name_of(mjOBJ_JOINT, j);
      c.slide_axis = X_HB.rotation().matrix() * Vec(m.jnt_axis + 3 * j).normalized();
      const double ref = m.qpos0[m.jnt_qposadr[j]];
      c.slide_min = m.jnt_range[2 * j] - ref;
      c.slide_max = m.jnt_range[2 * j + 1] - ref;
    }
    switch (m.geom_type[g]) {
      case mjGEOM_SPHERE:
        c.shape = CollisionGeom::Shape::kSphere;
        break;
      case mjGEOM_CAPSULE:
        c.shape = CollisionGeom::Shape::kCapsule;
        break;
      case mjGEOM_CYLINDER:
        c.shape = CollisionGeom::Shape::kCylinder;
        break;
      case mjGEOM_BOX:
        c.shape = CollisionGeom::Shape::kBox;
        break;
      default:
        c.shape = CollisionGeom::Shape::kOther;
    }
    c.size = Vec(m.geom_size + 3 * g);
    model.collision_geoms_.push_back(c);
  }
  // MuJoCo cameras look along −z with y up; the OpenCV frame flips y and z.
  const Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (int c = 0; c < m.ncam; ++c) {
    make_frame(name_of(mjOBJ_CAMERA, c), FrameKind::kCamera, m.cam_bodyid[c],
               QuatToMatrix(m.cam_quat + 4 * c) * flip, Vec(m.cam_pos + 3 * c));
    if (m.cam_mode[c] != mjCAMLIGHT_FIXED) {
      model.frames_.back().refusal =
          "is not a fixed camera (its pose depends on a tracking mode, not on joints)";
    }
  }

  // --- arms, cameras -----------------------------------------------------------------------------
  for (ArmDescription& arm : model.arms_) {
    const std::string prefix = "saki:arm:" + arm.name + ":";
    const std::string tcp = custom.Words(prefix + "tcp", 1)[0];
    if (mj_name2id(&m, mjOBJ_SITE, tcp.c_str()) < 0)
      custom.Fail("TCP site \"" + tcp + "\" missing");
    arm.tcp = model.frame(tcp, FrameKind::kSite);
    arm.finger_joints = custom.Words(prefix + "fingers");
    for (const std::string& f : arm.finger_joints) {
      const int j = mj_name2id(&m, mjOBJ_JOINT, f.c_str());
      if (j < 0 || m.jnt_type[j] != mjJNT_SLIDE || !m.jnt_limited[j]) {
        custom.Fail("finger joint \"" + f + "\" must exist and be a limited slide joint");
      }
      arm.max_opening += m.jnt_range[2 * j + 1];
    }
  }
  for (const std::string& name : custom.Words("saki:cameras")) {
    const int c = mj_name2id(&m, mjOBJ_CAMERA, name.c_str());
    if (c < 0) custom.Fail("camera \"" + name + "\" does not exist");
    CameraDescription cam;
    cam.name = name;
    cam.frame = model.frame(name, FrameKind::kCamera);
    cam.fovy = m.cam_fovy[c] * std::numbers::pi / 180.0;
    const Eigen::VectorXd size = custom.Numbers("saki:camera:" + name + ":resolution", 2);
    cam.intrinsics =
        CameraIntrinsics::FromFovy(cam.fovy, static_cast<int>(size[0]), static_cast<int>(size[1]));
    model.cameras_.push_back(cam);
  }
  if (custom.FindText("saki:stereo")) {
    const auto pair = custom.Words("saki:stereo", 2);
    for (const auto& n : pair) model.camera(n);  // must be declared cameras
    model.stereo_pair_ = {pair[0], pair[1]};
  }
  return model;
}

int Model::config_index(std::string_view joint_name) const {
  const auto it = std::find(config_names_.begin(), config_names_.end(), joint_name);
  SAKI_THROW_UNLESS(it != config_names_.end(), source_ + ": \"" + std::string(joint_name) +
                                                   "\" is not a whole-body configuration joint (" +
                                                   Join(config_names_) + ")");
  return static_cast<int>(it - config_names_.begin());
}

const ArmDescription& Model::arm(std::string_view name) const {
  for (const auto& a : arms_) {
    if (a.name == name) return a;
  }
  std::vector<std::string> names;
  for (const auto& a : arms_) names.push_back(a.name);
  throw Error(source_ + ": no arm named \"" + std::string(name) + "\" (arms: " + Join(names) + ")");
}

const CameraDescription& Model::camera(std::string_view name) const {
  for (const auto& c : cameras_) {
    if (c.name == name) return c;
  }
  std::vector<std::string> names;
  for (const auto& c : cameras_) names.push_back(c.name);
  throw Error(source_ + ": no robot camera named \"" + std::string(name) +
              "\" (cameras: " + Join(names) + ")");
}

Eigen::VectorXd Model::HomeConfiguration(const core::SE2& X_WB) const {
  Eigen::VectorXd z(nz());
  z << X_WB.x(), X_WB.y(), X_WB.angle(), Eigen::VectorXd::Zero(nz() - 3);
  for (const auto& arm : arms_) z.segment(arm.first_index, arm.dof()) = arm.home;
  return z;
}

bool Model::has_frame(std::string_view name, FrameKind kind) const {
  return std::any_of(frames_.begin(), frames_.end(), [&](const Frame& f) {
    return f.kind == kind && f.name == name && f.refusal.empty();
  });
}

FrameIndex Model::frame(std::string_view name, FrameKind kind) const {
  for (std::size_t i = 0; i < frames_.size(); ++i) {
    const Frame& f = frames_[i];
    if (f.kind != kind || f.name != name) continue;
    if (!f.refusal.empty()) {
      throw Error(source_ + ": " + KindName(kind) + " \"" + std::string(name) + "\" " + f.refusal);
    }
    return FrameIndex{static_cast<int>(i)};
  }
  throw Error(source_ + ": no " + KindName(kind) + " named \"" + std::string(name) + "\"");
}

const Model::Frame& Model::CheckedFrame(FrameIndex f) const {
  SAKI_THROW_UNLESS(f.value >= 0 && f.value < static_cast<int>(frames_.size()),
                    "robot::Model: invalid FrameIndex " + std::to_string(f.value));
  return frames_[f.value];
}

void Model::ApplyStep(const Step& step, const Eigen::Ref<const Eigen::VectorXd>& z, Matrix3d& R,
                      Vector3d& p, Vector3d* axis, Vector3d* anchor) const {
  if (step.has_offset) {
    p += R * step.p_offset;
    R = R * step.R_offset;
  }
  const double q = z[step.z_index] - step.q0;
  if (step.joint == JointKind::kSlide) {
    const Vector3d axis_W = R * step.axis;
    p += axis_W * q;
    if (axis) {
      *axis = axis_W;
      *anchor = p;
    }
    return;
  }
  const Vector3d anchor_W = step.anchor_is_origin ? p : Vector3d(p + R * step.anchor);
  if (axis) {
    *axis = R * step.axis;
    *anchor = anchor_W;
  }
  const double c = std::cos(q), s = step.axis_sign * std::sin(q);
  switch (step.axis_kind) {
    case AxisKind::kX:
      RotateAboutX(R, c, s);
      break;
    case AxisKind::kY:
      RotateAboutY(R, c, s);
      break;
    case AxisKind::kZ:
      RotateAboutZ(R, c, s);
      break;
    case AxisKind::kGeneral: {
      const Eigen::Matrix3d W = core::Hat(step.axis);  // axis_sign is 1 here
      R = R * (Matrix3d::Identity() + s * W + (1.0 - c) * W * W);
      break;
    }
  }
  if (!step.anchor_is_origin) p = anchor_W - R * step.anchor;
}

void Model::Forward(const Frame& frame, const Eigen::Ref<const Eigen::VectorXd>& z, Matrix3d* R_out,
                    Vector3d* p_out, Vector3d* axes, Vector3d* anchors) const {
  Matrix3d R = Matrix3d::Identity();
  Vector3d p = Vector3d::Zero();
  for (std::size_t k = 0; k < frame.steps.size(); ++k) {
    ApplyStep(frame.steps[k], z, R, p, axes ? axes + k : nullptr, anchors ? anchors + k : nullptr);
  }
  *p_out = p + R * frame.p_tail;
  *R_out = R * frame.R_tail;
}

void Model::Poses(std::span<const FrameIndex> frames, const Eigen::Ref<const Eigen::VectorXd>& z,
                  core::SE3* out) const {
  SAKI_THROW_UNLESS(z.size() == nz(), "robot::Model::Poses: z has size " +
                                          std::to_string(z.size()) + ", expected " +
                                          std::to_string(nz()));
  // The chain state after each step of the previous frame; a frame whose first m joints are the
  // previous frame's continues from there (the same joints in a tree mean the same steps).
  std::array<Matrix3d, kMaxChainJoints + 1> R_after;
  std::array<Vector3d, kMaxChainJoints + 1> p_after;
  R_after[0].setIdentity();
  p_after[0].setZero();
  const Frame* previous = nullptr;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& frame = CheckedFrame(frames[i]);
    std::size_t m = 0;
    if (previous != nullptr) {
      const std::size_t limit = std::min(previous->dofs.size(), frame.dofs.size());
      while (m < limit && previous->dofs[m] == frame.dofs[m]) ++m;
    }
    for (std::size_t k = m; k < frame.steps.size(); ++k) {
      R_after[k + 1] = R_after[k];
      p_after[k + 1] = p_after[k];
      ApplyStep(frame.steps[k], z, R_after[k + 1], p_after[k + 1], nullptr, nullptr);
    }
    const std::size_t n = frame.steps.size();
    out[i] = core::SE3(core::SO3::FromMatrixUnchecked(R_after[n] * frame.R_tail),
                       p_after[n] + R_after[n] * frame.p_tail);
    previous = &frame;
  }
}

core::SE3 Model::Pose(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z) const {
  const Frame& frame = CheckedFrame(f);
  SAKI_THROW_UNLESS(z.size() == nz(), "robot::Model::Pose: z has size " + std::to_string(z.size()) +
                                          ", expected " + std::to_string(nz()));
  Matrix3d R;
  Vector3d p;
  Forward(frame, z, &R, &p, nullptr, nullptr);
  return core::SE3(core::SO3::FromMatrixUnchecked(R), p);
}

void Model::PoseAndJacobian(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z,
                            core::SE3* X_WF, Eigen::Ref<Jacobian> J) const {
  const Frame& frame = CheckedFrame(f);
  const int n = static_cast<int>(frame.dofs.size());
  SAKI_THROW_UNLESS(z.size() == nz() && J.cols() == n,
                    "robot::Model::PoseAndJacobian: z has size " + std::to_string(z.size()) +
                        " (expected " + std::to_string(nz()) + "), J has " +
                        std::to_string(J.cols()) + " columns (expected " + std::to_string(n) + ")");
  std::array<Vector3d, kMaxChainJoints> axes, anchors;
  Matrix3d R;
  Vector3d p;
  Forward(frame, z, &R, &p, axes.data(), anchors.data());
  for (int k = 0; k < n; ++k) {
    if (frame.steps[k].joint == JointKind::kSlide) {
      J.col(k).head<3>() = axes[k];
      J.col(k).tail<3>().setZero();
    } else {
      J.col(k).head<3>() = axes[k].cross(p - anchors[k]);
      J.col(k).tail<3>() = axes[k];
    }
  }
  if (X_WF) *X_WF = core::SE3(core::SO3::FromMatrixUnchecked(R), p);
}

void Model::FullJacobian(FrameIndex f, const Eigen::Ref<const Eigen::VectorXd>& z,
                         Eigen::Ref<Jacobian> J) const {
  const Frame& frame = CheckedFrame(f);
  SAKI_THROW_UNLESS(J.cols() == nz(), "robot::Model::FullJacobian: J has " +
                                          std::to_string(J.cols()) + " columns, expected " +
                                          std::to_string(nz()));
  const int n = static_cast<int>(frame.dofs.size());
  Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxChainJoints> compact(6, n);  // no heap
  PoseAndJacobian(f, z, nullptr, compact);
  J.setZero();
  for (int k = 0; k < n; ++k) J.col(frame.dofs[k]) = compact.col(k);
}

}  // namespace saki::robot

#include "sim/world.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

#include "core/assets.h"
#include "core/error.h"

namespace saki::sim {
namespace {

std::string Name(const mjModel* m, mjtObj type, int id) {
  const char* n = mj_id2name(m, type, id);
  return n ? n : "(unnamed)";
}

// The actuator that drives joint `joint` directly (transmission = joint), of the wanted kind:
// a motor (gain 1, no bias) for configuration joints, a position servo for fingers.
int FindActuator(const mjModel* m, int joint, bool servo) {
  int found = -1;
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT || m->actuator_trnid[2 * a] != joint) continue;
    const bool is_servo = m->actuator_biastype[a] == mjBIAS_AFFINE;
    const bool is_motor = m->actuator_biastype[a] == mjBIAS_NONE &&
                          m->actuator_gainprm[a * mjNGAIN] == 1.0 && m->actuator_gear[6 * a] == 1.0;
    if ((servo && is_servo) || (!servo && is_motor)) found = a;
  }
  return found;
}

}  // namespace

std::filesystem::path World::Resolve(std::string_view file_or_name) {
  const std::filesystem::path as_path(file_or_name);
  if (as_path.has_extension() || as_path.has_parent_path()) return as_path;
  return core::AssetPath("worlds") / (std::string(file_or_name) + ".xml");
}

std::vector<std::string> World::BundledNames() {
  std::vector<std::string> names;
  const auto dir = core::AssetPath("worlds");
  if (!std::filesystem::is_directory(dir)) return names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".xml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

World World::Load(std::string_view file_or_name) {
  const std::filesystem::path file = Resolve(file_or_name);
  if (!std::filesystem::exists(file)) {
    std::string known;
    for (const auto& n : BundledNames()) known += (known.empty() ? "" : ", ") + n;
    throw Error(file.string() + ": no such world file (bundled worlds: " + known + ")");
  }
  char error[1024] = "";
  mjModel* m = mj_loadXML(file.string().c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) throw Error(file.string() + ": MuJoCo could not load the world: " + error);
  try {
    return World(m, file);
  } catch (...) {
    // The constructor owns `m` only once it completes.
    mj_deleteModel(m);
    throw;
  }
}

World::World(mjModel_* m, std::filesystem::path file)
    : file_(std::move(file)), robot_(robot::Model::FromMjModel(*m, file_.string())) {
  const robot::Model& r = robot_;
  for (int i = 0; i < r.nz(); ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, r.config_names()[i].c_str());
    qpos_adr_.push_back(m->jnt_qposadr[j]);
    dof_adr_.push_back(m->jnt_dofadr[j]);
    const int a = FindActuator(m, j, /*servo=*/false);
    if (a < 0) {
      throw Error(file_.string() + ": joint \"" + r.config_names()[i] +
                  "\" needs a <motor> actuator with gear 1 for the whole-body controller");
    }
    motor_.push_back(a);
  }
  for (const auto& arm : r.arms()) {
    std::vector<int> qpos, dof, servo;
    for (const auto& f : arm.finger_joints) {
      const int j = mj_name2id(m, mjOBJ_JOINT, f.c_str());
      const int a = FindActuator(m, j, /*servo=*/true);
      if (a < 0) {
        throw Error(file_.string() + ": finger joint \"" + f + "\" needs a <position> actuator");
      }
      qpos.push_back(m->jnt_qposadr[j]);
      dof.push_back(m->jnt_dofadr[j]);
      servo.push_back(a);
    }
    finger_qpos_.push_back(qpos);
    finger_dof_.push_back(dof);
    finger_servo_.push_back(servo);
  }
  m_ = m;  // owned from here on
  d_ = mj_makeData(m_);
  warning_counts_.assign(mjNWARNING, 0);
  SetConfiguration(robot_.HomeConfiguration());
  for (std::size_t arm = 0; arm < robot_.arms().size(); ++arm) {
    SetGripper(static_cast<int>(arm), robot_.arms()[arm].max_opening);
  }
}

World::World(World&& other) noexcept
    : m_(other.m_),
      d_(other.d_),
      file_(std::move(other.file_)),
      robot_(std::move(other.robot_)),
      qpos_adr_(std::move(other.qpos_adr_)),
      dof_adr_(std::move(other.dof_adr_)),
      motor_(std::move(other.motor_)),
      finger_qpos_(std::move(other.finger_qpos_)),
      finger_dof_(std::move(other.finger_dof_)),
      finger_servo_(std::move(other.finger_servo_)),
      warning_counts_(std::move(other.warning_counts_)) {
  other.m_ = nullptr;
  other.d_ = nullptr;
}

World::~World() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

void World::SetConfiguration(const Eigen::VectorXd& z) {
  SAKI_THROW_UNLESS(
      z.size() == robot_.nz() && z.allFinite(),
      "World::SetConfiguration: z must have " + std::to_string(robot_.nz()) + " finite entries");
  for (int i = 0; i < robot_.nz(); ++i) {
    d_->qpos[qpos_adr_[i]] = z[i];
    d_->qvel[dof_adr_[i]] = 0.0;
  }
  mj_forward(m_, d_);
}

Eigen::VectorXd World::Configuration() const {
  Eigen::VectorXd z(robot_.nz());
  for (int i = 0; i < robot_.nz(); ++i) z[i] = d_->qpos[qpos_adr_[i]];
  return z;
}

Eigen::VectorXd World::Rate() const {
  Eigen::VectorXd v(robot_.nz());
  for (int i = 0; i < robot_.nz(); ++i) v[i] = d_->qvel[dof_adr_[i]];
  return v;
}

double World::GripperOpening(int arm) const {
  double opening = 0;
  for (int adr : finger_qpos_.at(arm)) opening += d_->qpos[adr];
  return opening;
}

void World::SetGripper(int arm, double opening) {
  const auto& qpos = finger_qpos_.at(arm);
  const double each = std::clamp(opening, 0.0, robot_.arms()[arm].max_opening) / qpos.size();
  for (std::size_t k = 0; k < qpos.size(); ++k) {
    d_->qpos[qpos[k]] = each;
    d_->qvel[finger_dof_[arm][k]] = 0.0;
    d_->ctrl[finger_servo_[arm][k]] = each;
  }
  mj_forward(m_, d_);
}

bool World::Pinched(int body) const {
  for (const robot::ArmDescription& arm : robot_.arms()) {
    bool a = false, b = false;
    for (int c = 0; c < d_->ncon; ++c) {
      const int b1 = m_->geom_bodyid[d_->contact[c].geom1];
      const int b2 = m_->geom_bodyid[d_->contact[c].geom2];
      const int other = b1 == body ? b2 : b2 == body ? b1 : -1;
      if (other < 0) continue;
      const char* name = mj_id2name(m_, mjOBJ_BODY, other);
      if (name == nullptr) continue;
      const std::string n(name);
      a |= n == arm.name + "_finger_a";
      b |= n == arm.name + "_finger_b";
    }
    if (a && b) return true;
  }
  return false;
}

std::vector<World::Contact> World::Contacts() const {
  std::vector<Contact> out;
  auto name = [&](int body) {
    const char* n = mj_id2name(m_, mjOBJ_BODY, body);
    return n != nullptr ? std::string(n) : "body " + std::to_string(body);
  };
  for (int c = 0; c < d_->ncon; ++c) {
    const int b1 = m_->geom_bodyid[d_->contact[c].geom1];
    const int b2 = m_->geom_bodyid[d_->contact[c].geom2];
    if (b1 == 0 || b2 == 0) continue;
    out.push_back({name(b1), name(b2), d_->contact[c].dist});
  }
  return out;
}

int World::BodyId(std::string_view name) const {
  const int id = mj_name2id(m_, mjOBJ_BODY, std::string(name).c_str());
  if (id < 0) throw Error(file_.string() + ": no body named \"" + std::string(name) + "\"");
  return id;
}

int World::CameraId(std::string_view name) const {
  const int id = mj_name2id(m_, mjOBJ_CAMERA, std::string(name).c_str());
  if (id < 0) {
    std::string known;
    for (int c = 0; c < m_->ncam; ++c)
      known += (known.empty() ? "" : ", ") + Name(m_, mjOBJ_CAMERA, c);
    throw Error(file_.string() + ": no camera named \"" + std::string(name) +
                "\" (cameras: " + known + ")");
  }
  return id;
}

core::SE3 World::BodyPose(int body) const {
  const mjtNum* q = d_->xquat + 4 * body;
  const mjtNum* p = d_->xpos + 3 * body;
  return core::SE3(core::SO3::FromQuaternion(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), 1e-6),
                   Eigen::Vector3d(p[0], p[1], p[2]));
}

void World::SetFreeBodyPose(int body, const core::SE3& X_WB) {
  const int jnt = m_->body_jntadr[body];
  SAKI_THROW_UNLESS(
      m_->body_jntnum[body] == 1 && m_->jnt_type[jnt] == mjJNT_FREE,
      file_.string() + ": body \"" + Name(m_, mjOBJ_BODY, body) + "\" has no free joint");
  mjtNum* q = d_->qpos + m_->jnt_qposadr[jnt];
  const Eigen::Quaterniond quat = X_WB.rotation().ToQuaternion();
  q[0] = X_WB.translation().x();
  q[1] = X_WB.translation().y();
  q[2] = X_WB.translation().z();
  q[3] = quat.w();
  q[4] = quat.x();
  q[5] = quat.y();
  q[6] = quat.z();
  mju_zero(d_->qvel + m_->jnt_dofadr[jnt], 6);
  mj_forward(m_, d_);
}

void World::Step() {
  mj_step(m_, d_);
  CheckWarnings();
}

void World::Step1() { mj_step1(m_, d_); }

void World::Step2() {
  mj_step2(m_, d_);
  CheckWarnings();
}

double World::time() const { return d_->time; }
double World::timestep() const { return m_->opt.timestep; }

void World::CheckWarnings() {
  struct Check {
    int warning;
    const char* what;
  };
  static constexpr Check kChecks[] = {
      {mjWARN_CONTACTFULL, "the contact buffer is full: raise <size nconmax=...>"},
      {mjWARN_CNSTRFULL, "the constraint buffer is full: raise <size njmax=...>"},
      {mjWARN_BADQACC, "the simulation became unstable (bad acceleration)"},
      {mjWARN_BADQPOS, "the simulation became unstable (bad position)"},
      {mjWARN_BADQVEL, "the simulation became unstable (bad velocity)"},
      {mjWARN_BADCTRL, "a control input is not finite"},
  };
  for (const Check& c : kChecks) {
    const int n = d_->warning[c.warning].number;
    if (n > warning_counts_[c.warning]) {
      warning_counts_[c.warning] = n;
      throw Error(file_.string() + ": at t = " + std::to_string(d_->time) + " s: " + c.what +
                  " (nconmax " + std::to_string(m_->nconmax) + ", njmax " +
                  std::to_string(m_->njmax) + ")");
    }
  }
}

}  // namespace saki::sim

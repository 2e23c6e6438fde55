#include "robot/check.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <memory>
#include <numbers>
#include <random>

#include "core/error.h"
#include "robot/model.h"

namespace saki::robot {
namespace {

struct MjDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
  void operator()(mjData* d) const { mj_deleteData(d); }
};

Eigen::Matrix3d MjMatrix(const mjtNum* m) {
  Eigen::Matrix3d R;
  R << m[0], m[1], m[2], m[3], m[4], m[5], m[6], m[7], m[8];
  return R;
}

void Keep(double value, const char* frame, double* worst, std::string* where) {
  if (value > *worst) {
    *worst = value;
    *where = frame;
  }
}

}  // namespace

double KinematicsCheck::worst() const {
  return std::max(
      {pose_vs_mujoco, jacobian_vs_mujoco, jacobian_vs_finite_differences, collision_vs_mujoco});
}

KinematicsCheck CheckKinematics(const std::filesystem::path& mjcf, int samples,
                                std::uint64_t seed) {
  SAKI_THROW_UNLESS(samples > 0, "CheckKinematics: samples must be positive");
  const Model model = Model::LoadMjcf(mjcf);
  char error[1024] = "";
  std::unique_ptr<mjModel, MjDeleter> m(
      mj_loadXML(mjcf.string().c_str(), nullptr, error, sizeof(error)));
  if (!m) throw Error(mjcf.string() + ": " + error);
  std::unique_ptr<mjData, MjDeleter> d(mj_makeData(m.get()));

  const int nz = model.nz();
  std::vector<int> qpos_adr(nz), dof_adr(nz);
  for (int i = 0; i < nz; ++i) {
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, model.config_names()[i].c_str());
    qpos_adr[i] = m->jnt_qposadr[j];
    dof_adr[i] = m->jnt_dofadr[j];
  }
  struct Compared {
    FrameIndex frame;
    const char* name;
    const mjtNum* xpos;  // MuJoCo's result, in d
    const mjtNum* xmat;
    int body;
    bool camera;
  };
  std::vector<Compared> compared;
  auto add = [&](FrameKind kind, mjtObj type, int id, const mjtNum* xpos, const mjtNum* xmat,
                 int body) {
    const char* name = mj_id2name(m.get(), type, id);
    if (name != nullptr && model.has_frame(name, kind)) {
      compared.push_back(
          {model.frame(name, kind), name, xpos, xmat, body, kind == FrameKind::kCamera});
    }
  };
  for (int b = 1; b < m->nbody; ++b) {
    add(FrameKind::kBody, mjOBJ_BODY, b, d->xpos + 3 * b, d->xmat + 9 * b, b);
  }
  for (int s = 0; s < m->nsite; ++s) {
    add(FrameKind::kSite, mjOBJ_SITE, s, d->site_xpos + 3 * s, d->site_xmat + 9 * s,
        m->site_bodyid[s]);
  }
  for (int g = 0; g < m->ngeom; ++g) {
    add(FrameKind::kGeom, mjOBJ_GEOM, g, d->geom_xpos + 3 * g, d->geom_xmat + 9 * g,
        m->geom_bodyid[g]);
  }
  for (int c = 0; c < m->ncam; ++c) {
    add(FrameKind::kCamera, mjOBJ_CAMERA, c, d->cam_xpos + 3 * c, d->cam_xmat + 9 * c,
        m->cam_bodyid[c]);
  }

  KinematicsCheck report;
  report.collision_geoms = static_cast<int>(model.collision_geoms().size());
  report.samples = samples;
  report.frames = static_cast<int>(compared.size());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<> u(0.0, 1.0);
  const Eigen::Matrix3d flip = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Jacobian J(6, nz), J_mj(6, nz);
  std::vector<mjtNum> jacp(3 * m->nv), jacr(3 * m->nv);
  Eigen::VectorXd z(nz);
  constexpr double h = 1e-6;
  for (int sample = 0; sample < samples; ++sample) {
    z[0] = -5 + 10 * u(rng);
    z[1] = -5 + 10 * u(rng);
    z[2] = std::numbers::pi * (2 * u(rng) - 1);
    for (int i = 3; i < nz; ++i) {
      const double lo = std::max(model.lower()[i], -std::numbers::pi);
      const double hi = std::min(model.upper()[i], std::numbers::pi);
      z[i] = lo + (hi - lo) * u(rng);
    }
    mju_copy(d->qpos, m->qpos0, m->nq);
    for (int i = 0; i < nz; ++i) d->qpos[qpos_adr[i]] = z[i];
    // Sliding collision geoms (fingers) at a random travel.
    std::vector<double> travel(model.collision_geoms().size(), 0.0);
    for (std::size_t g = 0; g < travel.size(); ++g) {
      const CollisionGeom& c = model.collision_geoms()[g];
      if (c.slide_joint.empty()) continue;
      travel[g] = c.slide_min + (c.slide_max - c.slide_min) * u(rng);
      const int j = mj_name2id(m.get(), mjOBJ_JOINT, c.slide_joint.c_str());
      d->qpos[m->jnt_qposadr[j]] = m->qpos0[m->jnt_qposadr[j]] + travel[g];
    }
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    mj_camlight(m.get(), d.get());
    for (std::size_t g = 0; g < travel.size(); ++g) {
      const CollisionGeom& c = model.collision_geoms()[g];
      const core::SE3 X_BG(c.X_BG.rotation(), c.X_BG.translation() + c.slide_axis * travel[g]);
      const core::SE3 X = model.Pose(c.body, z) * X_BG;
      const Eigen::Vector3d p(d->geom_xpos[3 * c.geom], d->geom_xpos[3 * c.geom + 1],
                              d->geom_xpos[3 * c.geom + 2]);
      Keep(std::max(
               (X.translation() - p).cwiseAbs().maxCoeff(),
               (X.rotation().matrix() - MjMatrix(d->geom_xmat + 9 * c.geom)).cwiseAbs().maxCoeff()),
           c.name.c_str(), &report.collision_vs_mujoco, &report.collision_geom);
    }
    for (const Compared& c : compared) {
      const core::SE3 X = model.Pose(c.frame, z);
      const Eigen::Vector3d p(c.xpos[0], c.xpos[1], c.xpos[2]);
      const Eigen::Matrix3d R =
          c.camera ? Eigen::Matrix3d(MjMatrix(c.xmat) * flip) : MjMatrix(c.xmat);
      Keep(std::max((X.translation() - p).cwiseAbs().maxCoeff(),
                    (X.rotation().matrix() - R).cwiseAbs().maxCoeff()),
           c.name, &report.pose_vs_mujoco, &report.pose_frame);
      model.FullJacobian(c.frame, z, J);
      mj_jac(m.get(), d.get(), jacp.data(), jacr.data(), c.xpos, c.body);
      for (int i = 0; i < nz; ++i) {
        for (int r = 0; r < 3; ++r) {
          J_mj(r, i) = jacp[r * m->nv + dof_adr[i]];
          J_mj(3 + r, i) = jacr[r * m->nv + dof_adr[i]];
        }
      }
      Keep((J - J_mj).cwiseAbs().maxCoeff(), c.name, &report.jacobian_vs_mujoco,
           &report.jacobian_frame);
      // Central differences of the model's own forward kinematics, on the frame's columns.
      double fd_error = 0;
      for (int i : model.frame_dofs(c.frame)) {
        Eigen::VectorXd zp = z, zm = z;
        zp[i] += h;
        zm[i] -= h;
        const core::SE3 Xp = model.Pose(c.frame, zp), Xm = model.Pose(c.frame, zm);
        Eigen::Matrix<double, 6, 1> fd;
        fd.head<3>() = (Xp.translation() - Xm.translation()) / (2 * h);
        fd.tail<3>() = (Xp.rotation() * Xm.rotation().Inverse()).Log() / (2 * h);
        fd_error = std::max(fd_error, (fd - J.col(i)).cwiseAbs().maxCoeff());
      }
      Keep(fd_error, c.name, &report.jacobian_vs_finite_differences,
           &report.finite_difference_frame);
    }
  }
  return report;
}

}  // namespace saki::robot

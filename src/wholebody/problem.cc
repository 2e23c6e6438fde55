#include "wholebody/problem.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "wholebody/worker.h"

namespace saki::wholebody {

using Eigen::Matrix3d;
using Eigen::Vector3d;

const char* TermName(Term term) {
  switch (term) {
    case Term::kObject:
      return "object";
    case Term::kTcp:
      return "tcp";
    case Term::kVelocity:
      return "velocity";
    case Term::kAcceleration:
      return "acceleration";
    case Term::kBaseMotion:
      return "base_motion";
    case Term::kPosture:
      return "posture";
    case Term::kClearance:
      return "clearance";
    case Term::kSelfClearance:
      return "self_clearance";
    case Term::kView:
      return "view";
    case Term::kBaseVelocityLimit:
      return "base_velocity_limit";
    case Term::kApproachGuide:
      return "approach_guide";
    case Term::kContinuity:
      return "continuity";
    case Term::kCount:
      break;
  }
  return "?";
}

void Problem::Validate() const {
  SAKI_THROW_UNLESS(model != nullptr, "wholebody problem: no robot model");
  const int nz = model->nz();
  SAKI_THROW_UNLESS(K() >= 2,
                    "wholebody problem: needs at least two samples, has " + std::to_string(K()));
  SAKI_THROW_UNLESS(static_cast<int>(t.size()) == K(),
                    "wholebody problem: t has " + std::to_string(t.size()) + " entries for " +
                        std::to_string(K()) + " samples");
  SAKI_THROW_UNLESS(
      fixed_prefix >= 0 && fixed_prefix <= K(),
      "wholebody problem: fixed_prefix " + std::to_string(fixed_prefix) + " outside [0, K]");
  SAKI_THROW_UNLESS(n() >= 1, "wholebody problem: no optimised entries (dofs is empty)");
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    SAKI_THROW_UNLESS(dofs[i] >= 0 && dofs[i] < nz, "wholebody problem: dofs[" + std::to_string(i) +
                                                        "] = " + std::to_string(dofs[i]) +
                                                        " is not an index into z");
    SAKI_THROW_UNLESS(i == 0 || dofs[i] > dofs[i - 1],
                      "wholebody problem: dofs must be increasing");
  }
  for (int k = 0; k < K(); ++k) {
    SAKI_THROW_UNLESS(z_init[k].size() == nz && z_init[k].allFinite(),
                      "wholebody problem: z_init[" + std::to_string(k) + "] must have " +
                          std::to_string(nz) + " finite entries");
    SAKI_THROW_UNLESS(std::isfinite(t[k]) && (k == 0 || t[k] > t[k - 1]),
                      "wholebody problem: t must be finite and strictly increasing (sample " +
                          std::to_string(k) + ")");
  }
  SAKI_THROW_UNLESS(posture.size() == nz && posture.allFinite(),
                    "wholebody problem: posture must have " + std::to_string(nz) + " entries");
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const FrameGoal& g = goals[i];
    const std::string where = "wholebody problem: goals[" + std::to_string(i) + "]";
    SAKI_THROW_UNLESS(g.sample >= 0 && g.sample < K(), where + ": sample out of range");
    SAKI_THROW_UNLESS(g.count >= 1 && g.count <= 4, where + ": needs 1 to 4 points");
    SAKI_THROW_UNLESS(std::isfinite(g.weight) && g.weight >= 0, where + ": bad weight");
    SAKI_THROW_UNLESS(std::isfinite(g.allowance) && g.allowance >= 0 &&
                          std::isfinite(g.angle_allowance) && g.angle_allowance >= 0,
                      where + ": bad allowance " + std::to_string(g.allowance) + " m, " +
                          std::to_string(g.angle_allowance) + " rad");
    for (int p = 0; p < g.count; ++p) {
      SAKI_THROW_UNLESS(g.in_frame[p].allFinite() && g.target[p].allFinite(),
                        where + ": point " + std::to_string(p) + " is not finite");
    }
  }
  if (continuity) {
    const Continuity& c = *continuity;
    SAKI_THROW_UNLESS(static_cast<int>(c.reference.size()) == K(),
                      "wholebody problem: continuity.reference must have " + std::to_string(K()) +
                          " configurations, has " + std::to_string(c.reference.size()));
    for (int k = 0; k < K(); ++k) {
      SAKI_THROW_UNLESS(c.reference[k].size() == nz && c.reference[k].allFinite(),
                        "wholebody problem: continuity.reference[" + std::to_string(k) +
                            "] must have " + std::to_string(nz) + " finite entries");
    }
    SAKI_THROW_UNLESS(c.first >= 1 && c.last <= K() - 2,
                      "wholebody problem: continuity rows " + std::to_string(c.first) + " … " +
                          std::to_string(c.last) + " outside 1 … " + std::to_string(K() - 2));
    SAKI_THROW_UNLESS(std::isfinite(c.weight) && c.weight >= 0,
                      "wholebody problem: continuity.weight " + std::to_string(c.weight) +
                          " must be finite and non-negative");
  }
  for (const auto& pair : self_pairs) {
    SAKI_THROW_UNLESS(pair[0] >= 0 && pair[1] >= 0 && pair[0] < static_cast<int>(spheres.size()) &&
                          pair[1] < static_cast<int>(spheres.size()),
                      "wholebody problem: a self pair names a sphere that does not exist");
  }
}

// --- evaluation ----------------------------------------------------------------------------------

double BoxSignedDistance(const Matrix3d& R, const Vector3d& center, const Vector3d& half_size,
                         const Vector3d& p, Vector3d* gradient) {
  const Vector3d local = R.transpose() * (p - center);
  const Vector3d clamped = local.cwiseMax(-half_size).cwiseMin(half_size);
  const Vector3d outside = local - clamped;
  const double d_out = outside.norm();
  if (d_out > 1e-12) {
    *gradient = R * (outside / d_out);
    return d_out;
  }
  // Inside: the nearest face.
  const Vector3d depth = half_size - local.cwiseAbs();
  int axis = 0;
  depth.minCoeff(&axis);
  *gradient = (local[axis] >= 0 ? 1.0 : -1.0) * R.col(axis);
  return -depth[axis];
}

std::vector<SphereCluster> SphereClusters(const std::vector<Sphere>& spheres) {
  std::vector<SphereCluster> out;
  for (std::size_t s = 0; s < spheres.size(); ++s) {
    if (s == 0 || spheres[s].body != spheres[s - 1].body) {
      out.push_back({static_cast<int>(s), 0, Vector3d::Zero(), 0.0});
    }
    ++out.back().count;
    out.back().mean += spheres[s].center;
  }
  for (SphereCluster& c : out) {
    c.mean /= c.count;
    for (int s = c.first; s < c.first + c.count; ++s) {
      c.radius = std::max(c.radius, (spheres[s].center - c.mean).norm() + spheres[s].radius);
    }
  }
  return out;
}

double BoxSignedDistance(const Box& box, const Vector3d& p, Vector3d* gradient) {
  return BoxSignedDistance(box.pose.rotation().matrix(), box.pose.translation(), box.half_size, p,
                           gradient);
}

namespace {

Matrix3d Skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

}  // namespace

Evaluator::BoxCache::BoxCache(const Box& box)
    : R(box.pose.rotation().matrix()),
      center(box.pose.translation()),
      half_size(box.half_size),
      bound(box.half_size.norm()),
      ignore_groups(box.ignore_groups),
      first_sample(box.first_sample),
      last_sample(box.last_sample),
      extra_margin(box.extra_margin),
      extra_margin_groups(box.extra_margin_groups) {}

double Evaluator::BoxCache::Distance(const Vector3d& p, Vector3d* gradient) const {
  return BoxSignedDistance(R, center, half_size, p, gradient);
}

namespace {

// Fewest free samples for which an evaluation is split over two threads.
constexpr int kMinSplitSamples = 32;

}  // namespace

Evaluator::Evaluator(const Problem& problem) : Evaluator(problem, nullptr) {}

Evaluator::~Evaluator() = default;

Evaluator::Evaluator(const Problem& problem, const Evaluator* parent) : problem_(problem) {
  problem_.Validate();
  for (const Box& box : problem_.obstacles) obstacles_.emplace_back(box);
  for (const Box& box : problem_.body_boxes) body_boxes_.emplace_back(box);
  // Spheres that move relative to the base through an optimised arm joint.
  for (const Sphere& sphere : problem_.spheres) {
    bool moves = false;
    for (const int d : problem_.model->frame_dofs(sphere.body)) {
      if (d >= 3 &&
          std::find(problem_.dofs.begin(), problem_.dofs.end(), d) != problem_.dofs.end()) {
        moves = true;
      }
    }
    arm_moves_.push_back(moves ? 1 : 0);
  }
  column_of_z_.assign(problem_.model->nz(), -1);
  for (int i = 0; i < problem_.n(); ++i) column_of_z_[problem_.dofs[i]] = i;
  z_ = problem_.z_init;
  const std::size_t S = problem_.spheres.size();
  const robot::Model& model = *problem_.model;
  // A sphere body that no optimised arm joint moves is rigid in the base frame at each sample
  // (its other joints keep their z_init values): its spheres' centres in the base frame are
  // computed here once per sample, and an evaluation only carries them by the base pose. Checked
  // against the forward kinematics with the base moved, in case a model's base chain is not the
  // planar x, y, yaw that this assumes (then the body is posed by the kinematics).
  auto base_pose = [](const Eigen::VectorXd& z) {
    return core::SE3(core::SO3::FromMatrixUnchecked(
                         Eigen::AngleAxisd(z[2], Vector3d::UnitZ()).toRotationMatrix()),
                     Vector3d(z[0], z[1], 0.0));
  };
  auto rigid_in_base = [&](robot::FrameIndex body) {
    for (const int d : model.frame_dofs(body)) {
      if (d >= 3 && column_of_z_[d] >= 0) return false;
    }
    const Eigen::VectorXd& z0 = problem_.z_init.front();
    Eigen::VectorXd z1 = z0;
    z1[0] += 0.7;
    z1[1] -= 0.4;
    z1[2] += 1.1;
    const core::SE3 X_B = base_pose(z0).Inverse() * model.Pose(body, z0);
    const core::SE3 predicted = base_pose(z1) * X_B, actual = model.Pose(body, z1);
    return (predicted.translation() - actual.translation()).norm() < 1e-9 &&
           (predicted.rotation().matrix() - actual.rotation().matrix()).norm() < 1e-9;
  };
  std::vector<robot::FrameIndex> rigid_bodies;
  std::vector<int> rigid_body_of(S, -1);
  robot::FrameIndex previous_body;
  bool previous_rigid = false;
  for (std::size_t s = 0; s < S; ++s) {
    const Sphere& sphere = problem_.spheres[s];
    if (s == 0 || sphere.body != previous_body) {
      previous_body = sphere.body;
      previous_rigid = rigid_in_base(sphere.body);
      (previous_rigid ? rigid_bodies : moving_bodies_).push_back(sphere.body);
    }
    sphere_body_of_.push_back(previous_rigid ? -1 : static_cast<int>(moving_bodies_.size()) - 1);
    if (previous_rigid) rigid_body_of[s] = static_cast<int>(rigid_bodies.size()) - 1;
  }
  if (parent != nullptr) {
    rigid_c_B_ = parent->rigid_c_B_;
  } else {
    // From the first free sample on (clearance is evaluated there only); a sample whose
    // non-optimised joints are those of the sample before (the idle arm at rest) takes its
    // centres.
    const int K = problem_.K();
    auto table = std::make_shared<std::vector<Vector3d>>(S * K, Vector3d::Zero());
    std::vector<int> kept_joints;
    for (int d = 3; d < model.nz(); ++d) {
      if (column_of_z_[d] < 0) kept_joints.push_back(d);
    }
    std::vector<core::SE3> X(rigid_bodies.size());
    const int start = problem_.fixed_prefix;
    for (int k = start; k < K && !rigid_bodies.empty(); ++k) {
      const Eigen::VectorXd& z = problem_.z_init[k];
      Vector3d* row = table->data() + static_cast<std::size_t>(k) * S;
      const bool same =
          k > start && std::all_of(kept_joints.begin(), kept_joints.end(),
                                   [&](int d) { return z[d] == problem_.z_init[k - 1][d]; });
      if (same) {
        std::copy(row - S, row, row);
        continue;
      }
      model.Poses(rigid_bodies, z, X.data());
      const core::SE3 X_BW = base_pose(z).Inverse();
      for (std::size_t s = 0; s < S; ++s) {
        if (rigid_body_of[s] >= 0)
          row[s] = X_BW * (X[rigid_body_of[s]] * problem_.spheres[s].center);
      }
    }
    rigid_c_B_ = std::move(table);
  }
  // Clusters (runs of spheres on one body) and the self pairs' cluster pairs.
  clusters_ = SphereClusters(problem_.spheres);
  cluster_of_.assign(S, -1);
  for (std::size_t c = 0; c < clusters_.size(); ++c) {
    for (int s = clusters_[c].first; s < clusters_[c].first + clusters_[c].count; ++s) {
      cluster_of_[s] = static_cast<int>(c);
    }
  }
  for (std::size_t p = 0; p < problem_.self_pairs.size(); ++p) {
    const auto& pair = problem_.self_pairs[p];
    const std::array<int, 2> key{cluster_of_[pair[0]], cluster_of_[pair[1]]};
    auto it = std::find(cluster_pairs_.begin(), cluster_pairs_.end(), key);
    if (it == cluster_pairs_.end()) it = cluster_pairs_.insert(cluster_pairs_.end(), key);
    const int index = static_cast<int>(it - cluster_pairs_.begin());
    if (pair_runs_.empty() || pair_runs_.back().cluster_pair != index) {
      pair_runs_.push_back({static_cast<int>(p), static_cast<int>(p), index});
    }
    pair_runs_.back().end = static_cast<int>(p) + 1;
  }
  cluster_pair_near_.assign(cluster_pairs_.size(), 1);
  active_boxes_.reserve(obstacles_.size());
  cluster_c_.resize(clusters_.size());
  cluster_body_near_.assign(clusters_.size() * body_boxes_.size(), 1);
  cluster_near_boxes_.assign(clusters_.size() * obstacles_.size(), 0);
  cluster_near_count_.assign(clusters_.size(), 0);
  cluster_needed_.assign(clusters_.size(), 1);
  cluster_body_.assign(clusters_.size(), -1);
  cluster_against_body_.assign(clusters_.size(), 0);
  for (std::size_t c = 0; c < clusters_.size(); ++c) {
    cluster_body_[c] = sphere_body_of_[static_cast<std::size_t>(clusters_[c].first)];
    for (int s = clusters_[c].first; s < clusters_[c].first + clusters_[c].count; ++s) {
      if (problem_.spheres[s].group != Problem::kGroupBody && arm_moves_[s]) {
        cluster_against_body_[c] = 1;
      }
    }
  }
  if (parent != nullptr) {
    rigid_mean_B_ = parent->rigid_mean_B_;
  } else {
    const std::size_t C = clusters_.size();
    auto means = std::make_shared<std::vector<Vector3d>>(C * problem_.K(), Vector3d::Zero());
    for (int k = problem_.fixed_prefix; k < problem_.K(); ++k) {
      for (std::size_t c = 0; c < C; ++c) {
        if (cluster_body_[c] >= 0) continue;
        Vector3d sum = Vector3d::Zero();
        for (int s = clusters_[c].first; s < clusters_[c].first + clusters_[c].count; ++s) {
          sum += (*rigid_c_B_)[static_cast<std::size_t>(k) * S + s];
        }
        (*means)[static_cast<std::size_t>(k) * C + c] = sum / clusters_[c].count;
      }
    }
    rigid_mean_B_ = std::move(means);
  }
  body_X_.resize(moving_bodies_.size());
  sphere_c_.resize(S);
  sphere_J_.assign(S, Eigen::MatrixXd::Zero(3, problem_.n()));
  sphere_J_ready_.assign(S, 0);
  J_frame_.resize(6, robot::Model::kMaxChainJoints);
  Jr_.resize(6, 2 * problem_.n());
}

void Evaluator::SplitEvaluations(bool split) {
  const int free_samples = problem_.K() - problem_.fixed_prefix;
  split_enabled_ = split && free_samples >= kMinSplitSamples;
  if (!split_enabled_ || helper_) return;
  // Where the halves' work is about equal: a sample's spheres, smoothness and other rows cost
  // about six times a frame goal's kinematics (measured on the bundled can disposal: 2.5 µs a
  // sample, 0.4 µs a goal), and goals are not spread evenly (none on the free approach).
  std::vector<double> work(problem_.K(), 0.0);
  for (int k = problem_.fixed_prefix; k < problem_.K(); ++k) work[k] = 6.0;
  for (const FrameGoal& goal : problem_.goals) {
    if (goal.sample >= problem_.fixed_prefix) work[goal.sample] += 1.0;
  }
  double total = 0;
  for (double w : work) total += w;
  split_ = problem_.fixed_prefix;
  for (double done = 0; split_ < problem_.K() && done + work[split_] <= total / 2; ++split_) {
    done += work[split_];
  }
  split_ = std::clamp(split_, problem_.fixed_prefix + 8, problem_.K() - 8);
  helper_.reset(new Evaluator(problem_, this));
  helper_->split_ = split_;
  helper_->shared_H_.assign(6, Eigen::MatrixXd::Zero(problem_.n(), problem_.n()));
  helper_->shared_g_.setZero(2 * problem_.n());
}

Eigen::VectorXd Evaluator::Pack(const std::vector<Eigen::VectorXd>& z) const {
  const int n = problem_.n();
  Eigen::VectorXd x(problem_.K() * n);
  for (int k = 0; k < problem_.K(); ++k) {
    for (int i = 0; i < n; ++i) x[k * n + i] = z[k][problem_.dofs[i]];
  }
  return x;
}

void Evaluator::Unpack(const Eigen::VectorXd& x, std::vector<Eigen::VectorXd>* z) const {
  const int n = problem_.n();
  z->resize(problem_.K());
  for (int k = 0; k < problem_.K(); ++k) {
    (*z)[k] = problem_.z_init[k];
    for (int i = 0; i < n; ++i) (*z)[k][problem_.dofs[i]] = x[k * n + i];
  }
}

// Sinks receive residual blocks. Dense: m rows on one sample (m × n Jacobian). Pair: m rows on
// samples k and k + 1 (m × 2n). Scalar: one row on one variable `dof` at samples first .. first +
// count − 1 with the given coefficients (a finite difference or a posture term).
namespace {

struct CostSink {
  static constexpr bool kWantsInactive = false;
  static constexpr bool kWantsJacobian = false;
  template <class R, class J>
  void Dense(Term, int, const R&, const J&) {}
  template <class R, class J>
  void Pair(Term, int, const R&, const J&) {}
  void Scalar(Term, int, int, int, const double*, double) {}
};

// Small dense kernels for the sink (n ≤ 17, rows ≤ 6): plain loops beat Eigen's blocked
// products at these sizes.
template <class J>
void AddLowerJtJ(Eigen::MatrixXd& H, const J& A) {  // lower(H) += AᵀA
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  for (int j = 0; j < n; ++j) {
    for (int i = j; i < n; ++i) {
      double sum = 0;
      for (int r = 0; r < m; ++r) sum += A(r, i) * A(r, j);
      H(i, j) += sum;
    }
  }
}
template <class JB, class JA>
void AddJtJ(Eigen::MatrixXd& H, const JB& B, const JA& A) {  // H += BᵀA
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      double sum = 0;
      for (int r = 0; r < m; ++r) sum += B(r, i) * A(r, j);
      H(i, j) += sum;
    }
  }
}
template <class J, class R>
void AddJtr(double* g, const J& A, const R& r) {  // g[0 .. n) += Aᵀr
  const int n = static_cast<int>(A.cols()), m = static_cast<int>(A.rows());
  for (int i = 0; i < n; ++i) {
    double sum = 0;
    for (int k = 0; k < m; ++k) sum += A(k, i) * r[k];
    g[i] += sum;
  }
}

struct NormalSink {
  static constexpr bool kWantsInactive = false;
  static constexpr bool kWantsJacobian = true;
  std::vector<Eigen::MatrixXd>* H;
  Eigen::VectorXd* g;
  int n, fixed_prefix;
  // The second half of a split evaluation (rows whose last sample is ≥ split): the block columns
  // split − 2 and split − 1, and their entries of g, which the first half writes too, go to
  // shared_H (6 blocks) and shared_g (2 n) instead, added afterwards.
  int split = -1;
  Eigen::MatrixXd* shared_H = nullptr;
  double* shared_g = nullptr;

  Eigen::MatrixXd& Block(int i, int j) {
    if (j < split) return shared_H[Evaluator::BlockIndex(i, j) - 3 * (split - 2)];
    return (*H)[Evaluator::BlockIndex(i, j)];
  }
  double& G(int sample, int i) {
    if (sample < split) return shared_g[(sample - (split - 2)) * n + i];
    return (*g)[sample * n + i];
  }

  template <class R, class J>
  void Dense(Term, int k, const R& r, const J& Jk) {
    if (k < fixed_prefix) return;
    AddLowerJtJ(Block(k, k), Jk);
    AddJtr(&G(k, 0), Jk, r);
  }
  template <class R, class J>
  void Pair(Term, int k, const R& r, const J& Jab) {
    const auto Ja = Jab.leftCols(n);
    const auto Jb = Jab.rightCols(n);
    if (k >= fixed_prefix) {
      AddLowerJtJ(Block(k, k), Ja);
      AddJtr(&G(k, 0), Ja, r);
      AddJtJ(Block(k + 1, k), Jb, Ja);
    }
    if (k + 1 >= fixed_prefix) {
      AddLowerJtJ(Block(k + 1, k + 1), Jb);
      AddJtr(&G(k + 1, 0), Jb, r);
    }
  }
  void Scalar(Term, int dof, int first, int count, const double* c, double r) {
    for (int a = 0; a < count; ++a) {
      const int ka = first + a;
      if (ka < fixed_prefix) continue;
      G(ka, dof) += c[a] * r;
      for (int b = 0; b <= a; ++b) {
        const int kb = first + b;
        if (kb < fixed_prefix) continue;
        Block(ka, kb)(dof, dof) += c[a] * c[b];
      }
    }
  }
};

}  // namespace

struct Evaluator::Row {
  // Dense sink for tests: appends rows in emission order.
  static constexpr bool kWantsInactive = true;
  static constexpr bool kWantsJacobian = true;
  int n, K;
  std::vector<double> r;
  std::vector<Eigen::RowVectorXd> J;
  template <class R, class M>
  void Dense(Term, int k, const R& res, const M& Jk) {
    for (int i = 0; i < res.size(); ++i) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(K * n);
      row.segment(k * n, n) = Jk.row(i);
      r.push_back(res[i]);
      J.push_back(row);
    }
  }
  template <class R, class M>
  void Pair(Term, int k, const R& res, const M& Jab) {
    for (int i = 0; i < res.size(); ++i) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(K * n);
      row.segment(k * n, 2 * n) = Jab.row(i);
      r.push_back(res[i]);
      J.push_back(row);
    }
  }
  void Scalar(Term, int dof, int first, int count, const double* c, double res) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(K * n);
    for (int a = 0; a < count; ++a) row[(first + a) * n + dof] = c[a];
    r.push_back(res);
    J.push_back(row);
  }
};

template <class Sink>
double Evaluator::Run(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term,
                      Sink& sink) {
  const Problem& P = problem_;
  const robot::Model& model = *P.model;
  const int n = P.n(), K = P.K();
  per_term->fill(0.0);
  auto add_cost = [&](Term term, double squared) {
    (*per_term)[static_cast<int>(term)] += 0.5 * squared;
  };
  // Samples before F − 2 enter no evaluated term (the widest reach back is two samples).
  for (int k = std::max(0, P.fixed_prefix - 2); k < K; ++k) {
    for (int i = 0; i < n; ++i) z_[k][P.dofs[i]] = x[k * n + i];
  }
  // Compact frame Jacobian columns → variable columns of one sample (m × n block in Jr_).
  auto scatter = [&](robot::FrameIndex f, const Eigen::Ref<const Eigen::MatrixXd>& rows_by_dof,
                     Eigen::Ref<Eigen::MatrixXd> out) {
    out.setZero();
    const auto dofs = model.frame_dofs(f);
    for (std::size_t c = 0; c < dofs.size(); ++c) {
      const int col = column_of_z_[dofs[c]];
      if (col >= 0) out.col(col) += rows_by_dof.col(static_cast<Eigen::Index>(c));
    }
  };
  core::SE3 X;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::Model::kMaxChainJoints> Jp;
  // Terms that involve only fixed samples are constants: they are not evaluated.
  const int F = P.fixed_prefix;
  // A window evaluation emits only the rows whose last sample is in [window_lo_, window_hi_):
  // per-sample terms at k, pairs at k − 1, triples centred at k − 1 for k in the window.
  const bool windowed = window_lo_ >= 0;
  const int W0 = window_lo_, W1 = window_hi_;
  auto lo = [&](int from, int last_offset) {
    return windowed ? std::max(from, W0 - last_offset) : from;
  };
  auto hi = [&](int to, int last_offset) { return windowed ? std::min(to, W1 - last_offset) : to; };

  // 1. Frame goals: object points and TCP points.
  for (const FrameGoal& goal : P.goals) {
    const int k = goal.sample;
    if (k < F || (windowed && (k < W0 || k >= W1))) continue;
    const int m = static_cast<int>(model.frame_dofs(goal.frame).size());
    auto J = J_frame_.leftCols(m);
    model.PoseAndJacobian(goal.frame, z_[k], &X, J);
    const Matrix3d R = X.rotation().matrix();
    for (int p = 0; p < goal.count; ++p) {
      const Vector3d arm = R * goal.in_frame[p];
      const Vector3d r = goal.weight * (X.translation() + arm - goal.target[p]);
      add_cost(goal.term, r.squaredNorm());
      if constexpr (Sink::kWantsJacobian) {
        Jp.resize(3, m);
        Jp.noalias() = goal.weight * (J.topRows<3>() - Skew(arm) * J.bottomRows<3>());
        auto block = Jr_.topLeftCorner(3, n);
        scatter(goal.frame, Jp, block);
        sink.Dense(goal.term, k, r, block);
      } else {
        sink.Dense(goal.term, k, r, Jr_.topLeftCorner(3, n));
      }
    }
  }

  // 2. Smoothness, base motion and posture: scalar rows per variable.
  const Weights& w = P.weights;
  for (int i = 0; i < n; ++i) {
    const bool base = P.dofs[i] < 3;
    const double wv = base ? w.base_motion : w.velocity;
    const Term tv = base ? Term::kBaseMotion : Term::kVelocity;
    for (int k = lo(std::max(0, F - 1), 1); k < hi(K - 1, 1); ++k) {
      const double h = P.t[k + 1] - P.t[k];
      const double c[2] = {-wv / h, wv / h};
      const double r = c[0] * x[k * n + i] + c[1] * x[(k + 1) * n + i];
      add_cost(tv, r * r);
      sink.Scalar(tv, i, k, 2, c, r);
    }
    for (int k = lo(std::max(1, F - 1), 1); k < hi(K - 1, 1); ++k) {
      const double h1 = P.t[k] - P.t[k - 1], h2 = P.t[k + 1] - P.t[k];
      const double wa = w.acceleration;
      const double c[3] = {wa * 2 / (h1 * (h1 + h2)), -wa * 2 / (h1 * h2),
                           wa * 2 / (h2 * (h1 + h2))};
      const double r = c[0] * x[(k - 1) * n + i] + c[1] * x[k * n + i] + c[2] * x[(k + 1) * n + i];
      add_cost(Term::kAcceleration, r * r);
      sink.Scalar(Term::kAcceleration, i, k - 1, 3, c, r);
    }
    if (P.continuity && P.continuity->weight > 0) {
      const Continuity& cont = *P.continuity;
      const double wc = cont.weight / model.max_acceleration()[P.dofs[i]];
      const int dof = P.dofs[i];
      for (int k = lo(std::max(cont.first, std::max(1, F - 1)), 1); k < hi(cont.last + 1, 1); ++k) {
        const double h1 = P.t[k] - P.t[k - 1], h2 = P.t[k + 1] - P.t[k];
        const double c[3] = {wc * 2 / (h1 * (h1 + h2)), -wc * 2 / (h1 * h2),
                             wc * 2 / (h2 * (h1 + h2))};
        const double r = c[0] * (x[(k - 1) * n + i] - cont.reference[k - 1][dof]) +
                         c[1] * (x[k * n + i] - cont.reference[k][dof]) +
                         c[2] * (x[(k + 1) * n + i] - cont.reference[k + 1][dof]);
        add_cost(Term::kContinuity, r * r);
        sink.Scalar(Term::kContinuity, i, k - 1, 3, c, r);
      }
    }
    if (!base && w.posture > 0) {
      for (int k = lo(F, 0); k < hi(K, 0); ++k) {
        const double c[1] = {w.posture};
        const double r = w.posture * (x[k * n + i] - P.posture[P.dofs[i]]);
        add_cost(Term::kPosture, r * r);
        sink.Scalar(Term::kPosture, i, k, 1, c, r);
      }
    }
  }

  // 3. Clearance: spheres against scene boxes and the robot's own body boxes; sphere pairs. Per
  // sample, each sphere body's pose once; its Jacobian only when a constraint on it is active.
  if (!P.spheres.empty()) {
    Eigen::Matrix<double, 1, Eigen::Dynamic> row(1, n);
    const int S = static_cast<int>(P.spheres.size());
    for (int k = lo(F, 0); k < hi(K, 0); ++k) {
      const Matrix3d R_WB = Eigen::AngleAxisd(z_[k][2], Vector3d::UnitZ()).toRotationMatrix();
      const Vector3d t_WB(z_[k][0], z_[k][1], 0.0);
      if (!moving_bodies_.empty()) model.Poses(moving_bodies_, z_[k], body_X_.data());
      const Vector3d* rigid_c = rigid_c_B_->data() + static_cast<std::size_t>(k) * S;
      auto place = [&](int s) {
        const int b = sphere_body_of_[s];
        sphere_c_[s] =
            b < 0 ? Vector3d(R_WB * rigid_c[s] + t_WB) : body_X_[b] * P.spheres[s].center;
        sphere_J_ready_[s] = 0;
      };
      active_boxes_.clear();
      for (std::size_t b = 0; b < obstacles_.size(); ++b) {
        if (k >= obstacles_[b].first_sample && k <= obstacles_[b].last_sample) {
          active_boxes_.push_back(static_cast<int>(b));
        }
      }
      const std::size_t A = active_boxes_.size();
      if (Sink::kWantsInactive) {
        for (int s = 0; s < S; ++s) place(s);
      } else {
        // Per cluster (a body's spheres): its centre (a moving body's from its pose, without
        // placing its spheres), which obstacles, body boxes and other clusters it may reach; only
        // the spheres of clusters near something are placed. Conservative: a sphere farther than
        // its cluster's reach cannot touch what the cluster cannot.
        const std::size_t nb = body_boxes_.size();
        const Vector3d* rigid_mean =
            rigid_mean_B_->data() + static_cast<std::size_t>(k) * clusters_.size();
        for (std::size_t c = 0; c < clusters_.size(); ++c) {
          const SphereCluster& cluster = clusters_[c];
          const int body = cluster_body_[c];
          cluster_c_[c] =
              body >= 0 ? body_X_[body] * cluster.mean : Vector3d(R_WB * rigid_mean[c] + t_WB);
          int* near_boxes = cluster_near_boxes_.data() + c * obstacles_.size();
          int near_count = 0;
          for (std::size_t a = 0; a < A; ++a) {
            const BoxCache& box = obstacles_[active_boxes_[a]];
            const double reach =
                box.bound + cluster.radius + P.clearance_margin + box.extra_margin + 1e-9;
            if ((cluster_c_[c] - box.center).squaredNorm() <= reach * reach) {
              near_boxes[near_count++] = static_cast<int>(a);
            }
          }
          cluster_near_count_[c] = near_count;
          bool needed = near_count > 0;
          // Body boxes: only for arm spheres that move relative to the base (see below).
          if (cluster_against_body_[c]) {  // (read only for such clusters' spheres)
            const Vector3d c_B = R_WB.transpose() * (cluster_c_[c] - t_WB);
            for (std::size_t i = 0; i < nb; ++i) {
              const BoxCache& box = body_boxes_[i];
              const double reach = box.bound + cluster.radius + P.clearance_margin + 1e-9;
              const bool near = (c_B - box.center).squaredNorm() <= reach * reach;
              cluster_body_near_[c * nb + i] = near;
              needed = needed || near;
            }
          }
          cluster_needed_[c] = needed;
        }
        for (std::size_t c = 0; c < cluster_pairs_.size(); ++c) {
          const int a = cluster_pairs_[c][0], b = cluster_pairs_[c][1];
          const double reach =
              clusters_[a].radius + clusters_[b].radius + P.clearance_margin + 1e-9;
          cluster_pair_near_[c] = (cluster_c_[a] - cluster_c_[b]).squaredNorm() <= reach * reach;
          if (cluster_pair_near_[c]) cluster_needed_[a] = cluster_needed_[b] = 1;
        }
        for (std::size_t c = 0; c < clusters_.size(); ++c) {
          if (!cluster_needed_[c]) continue;
          for (int s = clusters_[c].first; s < clusters_[c].first + clusters_[c].count; ++s) {
            place(s);
          }
        }
      }
      // The sphere centre's Jacobian in variable columns (3 × n), computed on first use.
      auto sphere_jacobian = [&](int s) -> const Eigen::MatrixXd& {
        if (!sphere_J_ready_[s]) {
          const Sphere& sphere = P.spheres[s];
          const int m = static_cast<int>(model.frame_dofs(sphere.body).size());
          auto J = J_frame_.leftCols(m);
          core::SE3 Xb;
          model.PoseAndJacobian(sphere.body, z_[k], &Xb, J);
          const Vector3d arm = Xb.rotation().matrix() * sphere.center;
          Jp.resize(3, m);
          Jp.noalias() = J.topRows<3>() - Skew(arm) * J.bottomRows<3>();
          scatter(sphere.body, Jp, sphere_J_[s]);
          sphere_J_ready_[s] = 1;
        }
        return sphere_J_[s];
      };
      auto emit = [&](Term term, double residual, const Eigen::Matrix<double, 1, 3>& dr_dc, int s,
                      int minus_s, bool arm_only) {
        add_cost(term, residual * residual);
        if constexpr (Sink::kWantsJacobian) {
          row.setZero();
          if (residual > 0) {
            row.noalias() = dr_dc * sphere_jacobian(s);
            if (minus_s >= 0) row.noalias() -= dr_dc * sphere_jacobian(minus_s);
            if (arm_only) {  // body boxes move with the base: only the arm joints count
              for (int i = 0; i < n; ++i) {
                if (P.dofs[i] < 3) row[i] = 0;
              }
            }
          }
        }
        Eigen::Matrix<double, 1, 1> rv(residual);
        sink.Dense(term, k, rv, row);
      };
      const std::size_t clusters = clusters_.size(), boxes = obstacles_.size();
      const std::size_t body_boxes = body_boxes_.size();
      for (std::size_t cl = 0; cl < clusters; ++cl) {
        if (!Sink::kWantsInactive && !cluster_needed_[cl]) continue;
        const char* near_body = cluster_body_near_.data() + cl * body_boxes;
        // The active obstacles the cluster is near (all of them when every row is wanted).
        const int* near_boxes = cluster_near_boxes_.data() + cl * boxes;
        const int near_count = Sink::kWantsInactive ? static_cast<int>(A) : cluster_near_count_[cl];
        const int s_end = clusters_[cl].first + clusters_[cl].count;
        for (int s = clusters_[cl].first; s < s_end; ++s) {
          const Sphere& sphere = P.spheres[s];
          const Vector3d& c = sphere_c_[s];
          const unsigned bit = 1u << sphere.group;
          for (int q = 0; q < near_count; ++q) {
            const std::size_t a = Sink::kWantsInactive ? static_cast<std::size_t>(q)
                                                       : static_cast<std::size_t>(near_boxes[q]);
            const BoxCache& box = obstacles_[active_boxes_[a]];
            if (box.ignore_groups & bit) continue;
            const double margin =
                P.clearance_margin + ((box.extra_margin_groups & bit) ? box.extra_margin : 0.0);
            // Broad phase: bounding spheres.
            const double reach = box.bound + sphere.radius + margin;
            if (!Sink::kWantsInactive && (c - box.center).squaredNorm() > reach * reach) continue;
            Vector3d grad;
            const double violation = margin - (box.Distance(c, &grad) - sphere.radius);
            if (violation <= 0 && !Sink::kWantsInactive) continue;
            emit(Term::kClearance, violation > 0 ? w.clearance * violation : 0.0,
                 -w.clearance * grad.transpose(), s, -1, false);
          }
          if (sphere.group == Problem::kGroupBody) continue;
          if (!arm_moves_[s]) continue;  // fixed relative to the body boxes: a constant
          const Vector3d c_B = R_WB.transpose() * (c - t_WB);  // the boxes are fixed in the base
          for (std::size_t i = 0; i < body_boxes; ++i) {
            const BoxCache& body = body_boxes_[i];
            if (!Sink::kWantsInactive && !near_body[i]) continue;
            if (body.ignore_groups & bit) continue;
            const double reach = body.bound + sphere.radius + P.clearance_margin;
            if (!Sink::kWantsInactive && (c_B - body.center).squaredNorm() > reach * reach)
              continue;
            Vector3d grad_B;
            const double violation =
                P.clearance_margin - (body.Distance(c_B, &grad_B) - sphere.radius);
            if (violation <= 0 && !Sink::kWantsInactive) continue;
            emit(Term::kSelfClearance, violation > 0 ? w.self_clearance * violation : 0.0,
                 -w.self_clearance * (R_WB * grad_B).transpose(), s, -1, true);
          }
        }
      }
      for (const PairRun& run : pair_runs_) {
        if (!Sink::kWantsInactive && !cluster_pair_near_[run.cluster_pair]) continue;
        for (int p = run.begin; p < run.end; ++p) {
          const auto& pair = P.self_pairs[p];
          const Vector3d diff = sphere_c_[pair[0]] - sphere_c_[pair[1]];
          const double dist = diff.norm();
          const double violation =
              P.clearance_margin + P.spheres[pair[0]].radius + P.spheres[pair[1]].radius - dist;
          if (violation <= 0 && !Sink::kWantsInactive) continue;
          const bool active = violation > 0 && dist > 1e-12;
          emit(Term::kSelfClearance, active ? w.self_clearance * violation : 0.0,
               active ? Eigen::Matrix<double, 1, 3>(-w.self_clearance * diff.transpose() / dist)
                      : Eigen::Matrix<double, 1, 3>::Zero(),
               pair[0], pair[1], false);
        }
      }
    }
  }

  // 4. View: the camera's optical axis toward a point.
  if (P.view) {
    const ViewGoal& v = *P.view;
    const int m = static_cast<int>(model.frame_dofs(v.camera).size());
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, robot::Model::kMaxChainJoints> Jv(3, m);
    for (int k = lo(std::max(F, v.first_sample), 0); k < hi(std::min(K, v.last_sample + 1), 0);
         ++k) {
      auto J = J_frame_.leftCols(m);
      model.PoseAndJacobian(v.camera, z_[k], &X, J);
      const Vector3d f = X.rotation().matrix().col(2);
      const Vector3d to = v.point - X.translation();
      const double L = std::max(to.norm(), 1e-6);
      const Vector3d d = to / L;
      const Vector3d r = v.weight * (f - d);
      add_cost(Term::kView, r.squaredNorm());
      if constexpr (Sink::kWantsJacobian) {
        Jv.noalias() = v.weight * (-Skew(f) * J.bottomRows<3>() +
                                   (Matrix3d::Identity() - d * d.transpose()) / L * J.topRows<3>());
        auto block = Jr_.topLeftCorner(3, n);
        scatter(v.camera, Jv, block);
        sink.Dense(Term::kView, k, r, block);
      } else {
        sink.Dense(Term::kView, k, r, Jr_.topLeftCorner(3, n));
      }
    }
  }

  // 5. Base velocity limit at the nominal timing: base-frame rates beyond the limits.
  if (w.base_velocity_limit > 0 && n >= 3 && P.dofs[0] == 0 && P.dofs[1] == 1 && P.dofs[2] == 2) {
    const Eigen::VectorXd& vmax = model.max_velocity();
    for (int k = lo(std::max(0, F - 1), 1); k < hi(K - 1, 1); ++k) {
      const double h = P.t[k + 1] - P.t[k];
      const double yaw = x[k * n + 2];
      const double c = std::cos(yaw), s = std::sin(yaw);
      const double dx = x[(k + 1) * n] - x[k * n], dy = x[(k + 1) * n + 1] - x[k * n + 1];
      const double dyaw = x[(k + 1) * n + 2] - x[k * n + 2];
      const double v[3] = {(c * dx + s * dy) / h, (-s * dx + c * dy) / h, dyaw / h};
      for (int i = 0; i < 3; ++i) {
        const double excess = std::abs(v[i]) - vmax[i];
        if (excess <= 0 && !Sink::kWantsInactive) continue;
        const double residual = excess > 0 ? w.base_velocity_limit * excess : 0.0;
        add_cost(Term::kBaseVelocityLimit, residual * residual);
        auto Jab = Jr_.topLeftCorner(1, 2 * n);
        Jab.setZero();
        if constexpr (Sink::kWantsJacobian) {
          if (excess > 0) {
            const double sign = v[i] >= 0 ? 1.0 : -1.0, scale = w.base_velocity_limit * sign / h;
            // dv/d(dx, dy, dyaw) and dv/dyaw_k.
            double gx = 0, gy = 0, gyaw = 0, gk = 0;
            if (i == 0) gx = c, gy = s, gk = -s * dx + c * dy;
            if (i == 1) gx = -s, gy = c, gk = -c * dx - s * dy;
            if (i == 2) gyaw = 1;
            Jab(0, 0) = -scale * gx;
            Jab(0, 1) = -scale * gy;
            Jab(0, 2) = scale * (gk - gyaw);
            Jab(0, n + 0) = scale * gx;
            Jab(0, n + 1) = scale * gy;
            Jab(0, n + 2) = scale * gyaw;
          }
        }
        Eigen::Matrix<double, 1, 1> rv(residual);
        sink.Pair(Term::kBaseVelocityLimit, k, rv, Jab);
      }
    }
  }
  double total = 0;
  for (double c : *per_term) total += c;
  return total;
}

double Evaluator::Evaluate(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term,
                           std::vector<Eigen::MatrixXd>* H, Eigen::VectorXd* g) {
  const int F = problem_.fixed_prefix, n = problem_.n();
  // Each half clears the block columns it owns (the first half those before split_).
  auto clear = [&](int from, int to) {
    for (int b = 3 * from; b < 3 * to; ++b) (*H)[b].setZero();
    g->segment(from * n, (to - from) * n).setZero();
  };
  if (!split_enabled_) {
    if (H != nullptr) clear(F, problem_.K());
    if (H == nullptr) {
      CostSink sink;
      return Run(x, per_term, sink);
    }
    NormalSink sink{H, g, n, F};
    return Run(x, per_term, sink);
  }
  // Split: the second half on the worker thread while this one does the first, or here after it
  // when there is no worker free (the same arithmetic either way).
  std::array<double, kTermCount> second{};
  double second_cost = 0;
  auto second_half = [&] { second_cost = helper_->RunSecondHalf(x, &second, H, g); };
  const bool handed_over = internal::RunOnWorker(second_half);
  window_lo_ = 0;
  window_hi_ = split_;
  double cost = 0;
  try {
    if (H != nullptr) clear(F, split_);
    if (H == nullptr) {
      CostSink sink;
      cost = Run(x, per_term, sink);
    } else {
      NormalSink sink{H, g, n, F};
      cost = Run(x, per_term, sink);
    }
  } catch (...) {
    window_lo_ = window_hi_ = -1;
    if (handed_over)
      internal::FinishOnWorker();  // the worker must be done with this frame's lambda
    throw;
  }
  window_lo_ = window_hi_ = -1;
  if (!handed_over || !internal::FinishOnWorker()) second_half();
  for (int t = 0; t < kTermCount; ++t) (*per_term)[t] += second[t];
  if (H != nullptr) {
    // The shared columns: the second half wrote them to the helper's own storage.
    for (int b = 0; b < 6; ++b) {
      const int index = 3 * (split_ - 2) + b;
      if (index >= 3 * F) (*H)[index] += helper_->shared_H_[b];
    }
    for (int j = 0; j < 2 * n; ++j) {
      const int entry = (split_ - 2) * n + j;
      if (entry >= F * n) (*g)[entry] += helper_->shared_g_[j];
    }
  }
  return cost + second_cost;
}

double Evaluator::RunSecondHalf(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term,
                                std::vector<Eigen::MatrixXd>* H, Eigen::VectorXd* g) {
  // This is the helper: split_ is the parent's.
  window_lo_ = split_;
  window_hi_ = problem_.K();
  double cost = 0;
  if (H == nullptr) {
    CostSink sink;
    cost = Run(x, per_term, sink);
  } else {
    for (int b = 3 * split_; b < 3 * problem_.K(); ++b) (*H)[b].setZero();
    g->tail((problem_.K() - split_) * problem_.n()).setZero();
    for (Eigen::MatrixXd& B : shared_H_) B.setZero();
    shared_g_.setZero();
    NormalSink sink{
        H, g, problem_.n(), problem_.fixed_prefix, split_, shared_H_.data(), shared_g_.data()};
    cost = Run(x, per_term, sink);
  }
  window_lo_ = window_hi_ = -1;
  return cost;
}

// Rows of one window, written where Ceres wants them: residuals in order, Jacobians row-major per
// sample of the window (first = the window's first sample).
struct Evaluator::WindowSink {
  static constexpr bool kWantsInactive = true;
  static constexpr bool kWantsJacobian = true;
  int n, first, blocks;  // the window's samples: first … first + blocks − 1
  double* residuals;     // or null: count only
  double** jacobians;    // or null; entries may be null
  int rows = 0;
  void Put(int sample, int row, int col, double v) {
    if (jacobians && jacobians[sample - first]) jacobians[sample - first][row * n + col] = v;
  }
  void ClearRow(int row, int samples) {
    if (!jacobians) return;
    for (int b = 0; b < samples; ++b) {
      if (jacobians[b]) std::fill(jacobians[b] + row * n, jacobians[b] + (row + 1) * n, 0.0);
    }
  }
  template <class R, class J>
  void Dense(Term, int k, const R& r, const J& Jk) {
    for (int i = 0; i < r.size(); ++i, ++rows) {
      if (!residuals) continue;
      residuals[rows] = r[i];
      ClearRow(rows, blocks);
      for (int c = 0; c < n; ++c) Put(k, rows, c, Jk(i, c));
    }
  }
  template <class R, class J>
  void Pair(Term, int k, const R& r, const J& Jab) {
    for (int i = 0; i < r.size(); ++i, ++rows) {
      if (!residuals) continue;
      residuals[rows] = r[i];
      ClearRow(rows, blocks);
      for (int c = 0; c < n; ++c) {
        if (k >= first) Put(k, rows, c, Jab(i, c));
        Put(k + 1, rows, c, Jab(i, n + c));
      }
    }
  }
  void Scalar(Term, int dof, int first_sample, int count, const double* c, double r) {
    if (residuals) {
      residuals[rows] = r;
      ClearRow(rows, blocks);
      for (int a = 0; a < count; ++a) {
        if (first_sample + a >= first) Put(first_sample + a, rows, dof, c[a]);
      }
    }
    ++rows;
  }
};

int Evaluator::WindowRows(int k) {
  SAKI_THROW_UNLESS(k >= 0 && k < problem_.K(),
                    "Evaluator::WindowRows: no sample " + std::to_string(k));
  window_x_.setZero(problem_.K() * problem_.n());
  for (int j = 0; j < problem_.K(); ++j) {
    for (int i = 0; i < problem_.n(); ++i) {
      window_x_[j * problem_.n() + i] = problem_.z_init[j][problem_.dofs[i]];
    }
  }
  WindowSink sink{problem_.n(), std::max(0, k - 2), k - std::max(0, k - 2) + 1, nullptr, nullptr};
  std::array<double, kTermCount> per_term;
  window_lo_ = k;
  window_hi_ = k + 1;
  Run(window_x_, &per_term, sink);
  window_lo_ = window_hi_ = -1;
  return sink.rows;
}

void Evaluator::EvaluateWindow(int k, const double* const* x, double* residuals,
                               double** jacobians) {
  const int n = problem_.n(), first = std::max(0, k - 2);
  if (window_x_.size() != problem_.K() * n) WindowRows(k);
  for (int j = first; j <= k; ++j) {
    for (int i = 0; i < n; ++i) window_x_[j * n + i] = x[j - first][i];
  }
  WindowSink sink{n, first, k - first + 1, residuals, jacobians};
  std::array<double, kTermCount> per_term;
  window_lo_ = k;
  window_hi_ = k + 1;
  Run(window_x_, &per_term, sink);
  window_lo_ = window_hi_ = -1;
}

void Evaluator::DenseResidual(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  Row sink{problem_.n(), problem_.K(), {}, {}};
  std::array<double, kTermCount> per_term;
  Run(x, &per_term, sink);
  r->resize(static_cast<Eigen::Index>(sink.r.size()));
  J->resize(static_cast<Eigen::Index>(sink.r.size()), problem_.K() * problem_.n());
  for (std::size_t i = 0; i < sink.r.size(); ++i) {
    (*r)[static_cast<Eigen::Index>(i)] = sink.r[i];
    J->row(static_cast<Eigen::Index>(i)) = sink.J[i];
  }
}

}  // namespace saki::wholebody

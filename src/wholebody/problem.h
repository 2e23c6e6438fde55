#pragma once

#include <array>
#include <climits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/se3.h"
#include "robot/model.h"

/// Whole-body kinematic imitation (paper §Whole-Body Kinematic Imitation, eq. 1): a least-squares
/// problem over K samples of the whole-body configuration z_k = (b_k ∈ SE(2), q_k).
///
///   min Σ_k Σ_l ‖F_E(z_k) ᴱT_O p_lᴼ − p*_kl‖²_W  +  smoothness + base motion + posture
///             + clearance + self-clearance + view + base-velocity penalty
///   s.t. joint bounds, fixed boundary samples.
///
/// The optimised entries of z are a subset (the base and one or both arms, `Problem::dofs`); the
/// rest keep the values of `z_init`. Every residual involves at most three consecutive samples,
/// so the Gauss–Newton normal equations are block-banded (bandwidth two blocks).
namespace saki::wholebody {

/// The cost terms, for reporting.
enum class Term {
  kObject,             ///< object point residuals (supported components)
  kTcp,                ///< TCP pose targets (approach, retreat, support)
  kVelocity,           ///< smoothness: arm joint velocity by finite differences
  kAcceleration,       ///< smoothness: acceleration by finite differences
  kBaseMotion,         ///< base velocity by finite differences
  kPosture,            ///< arm joints toward the rest posture
  kClearance,          ///< robot spheres against scene boxes (signed distance with margin)
  kSelfClearance,      ///< arm spheres against the other arm and the robot's own body
  kView,               ///< head camera toward an entity during adjustable transfer
  kBaseVelocityLimit,  ///< base-frame speed beyond the limit at the nominal timing
  /// weak TCP pose targets that extend the straight final approach back into the free approach
  /// (the gripper comes in from behind the pre-grasp, turned as it will grasp); not measured
  kApproachGuide,
  kContinuity,  ///< a replacement plan's deviation from its source, smooth after the boundary
  kCount
};
inline constexpr int kTermCount = static_cast<int>(Term::kCount);
const char* TermName(Term term);

/// Up to four points fixed in a robot frame, each to be at a world point. Object point residuals
/// use points p_lᴼ of the object carried into the TCP frame by the prepared attachment ᴱT_O; a TCP
/// pose target uses points of the TCP frame itself. Orientation is constrained only as far as the
/// points span it: one point constrains position, two points along an axis constrain that axis
/// and leave the spin about it free, three non-collinear points constrain the full orientation.
struct FrameGoal {
  int sample = 0;
  robot::FrameIndex frame;
  int count = 0;
  /// points in the frame
  std::array<Eigen::Vector3d, 4> in_frame = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                             Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector3d, 4> target = in_frame;  ///< where they should be, world
  double weight = 1.0;                               ///< [1/m]
  Term term = Term::kObject;
  /// [m] how far the origin may miss its target, and [rad] how far the orientation may turn from
  /// it, before the miss counts as an error (MeasureErrors): 0 for the demonstration's targets;
  /// the retreat's later samples, the robot's own way clear of what it released, allow some
  /// (BuildOptions::retreat_allowance). The cost does not see them.
  double allowance = 0;
  double angle_allowance = 0;
};

/// A collision sphere fixed in a robot body.
struct Sphere {
  robot::FrameIndex body;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< in the body frame
  double radius = 0.05;                              ///< [m]
  int group = 0;                                     ///< bit index: see Problem::kGroup*
  std::string name;
};

/// A run of consecutive spheres on one body (Problem::spheres is sorted by body): they move
/// rigidly together, so every one lies within `radius` of `mean` at any configuration — a
/// bound for broad phases.
struct SphereCluster {
  int first = 0, count = 0;                        ///< spheres [first, first + count)
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  ///< of their centres, in the body frame
  double radius = 0;                               ///< [m] the farthest sphere surface from `mean`
};
std::vector<SphereCluster> SphereClusters(const std::vector<Sphere>& spheres);

/// An oriented box: a scene entity (world frame) or part of the robot's own body (base frame).
struct Box {
  core::SE3 pose;                                       ///< box centre and axes
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();  ///< [m]
  std::string name;
  unsigned ignore_groups = 0;  ///< sphere groups (bit masks) this box does not constrain
  int first_sample = 0, last_sample = INT_MAX;  ///< samples it applies to
  /// [m] added to Problem::clearance_margin for the spheres of `extra_margin_groups` (bit masks)
  double extra_margin = 0;
  unsigned extra_margin_groups = 0;
};

/// Signed distance [m] from `p` to the box (negative inside: minus the depth below the nearest
/// face) and its unit gradient, world frame.
double BoxSignedDistance(const Box& box, const Eigen::Vector3d& p, Eigen::Vector3d* gradient);
/// The same for a box given by its rotation matrix, centre and half sizes.
double BoxSignedDistance(const Eigen::Matrix3d& R, const Eigen::Vector3d& center,
                         const Eigen::Vector3d& half_size, const Eigen::Vector3d& p,
                         Eigen::Vector3d* gradient);

/// Turn the head camera's optical axis toward a world point over a range of samples.
struct ViewGoal {
  int first_sample = 0, last_sample = 0;
  robot::FrameIndex camera;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double weight = 0.05;
};

struct Weights {
  double velocity = 0.02;      ///< [s/rad] per arm joint rate
  double acceleration = 0.01;  ///< [s²/rad]
  double base_motion = 0.15;   ///< [s/m] per base rate (x, y; yaw in s/rad)
  double posture = 0.02;       ///< [1/rad]
  double clearance = 50.0;     ///< [1/m] inside the margin
  double self_clearance = 50.0;
  double base_velocity_limit = 10.0;  ///< [s/m] beyond the limit
};

/// A replacement plan's continuity with its source (Replan): the robot arrives at the boundary
/// moving along the source path and can bend away from it only as fast as its acceleration
/// limits allow, so over the rows centred at samples `first` … `last` the deviation from the
/// source, δ = z − reference, enters by its acceleration by finite differences, per coordinate
/// over that coordinate's acceleration limit. Keeping the source costs nothing; a revision that
/// starts with a kink (a few millimetres from one sample to the next at speed are enough for the
/// base) costs as much as it would take to follow.
struct Continuity {
  std::vector<Eigen::VectorXd> reference;  ///< K full configurations: the source path
  int first = 1, last = 0;                 ///< rows centred at samples first … last
  double weight = 0;                       ///< on δ̈ / limit (dimensionless)
};

struct Problem {
  /// Sphere groups (bit indices). Shoulders: arm parts with fewer than three arm joints in their
  /// chain, next to the torso by construction.
  static constexpr int kGroupBody = 0, kGroupLeftArm = 1, kGroupLeftGripper = 2, kGroupRightArm = 3,
                       kGroupRightGripper = 4, kGroupLeftShoulder = 5, kGroupRightShoulder = 6;

  const robot::Model* model = nullptr;
  std::vector<int> dofs;                ///< optimised entries of z (n), base first
  std::vector<Eigen::VectorXd> z_init;  ///< K full configurations: the initial guess
  std::vector<double> t;                ///< [s] nominal time of each sample (finite differences)
  int fixed_prefix = 1;                 ///< samples 0 .. fixed_prefix − 1 are not optimised
  std::vector<FrameGoal> goals;
  std::vector<Sphere> spheres;
  std::vector<Box> obstacles;                  ///< world frame
  std::vector<Box> body_boxes;                 ///< base frame (chassis, torso): against arm spheres
  std::vector<std::array<int, 2>> self_pairs;  ///< sphere index pairs (different arms)
  std::optional<ViewGoal> view;
  std::optional<Continuity> continuity;
  Eigen::VectorXd posture;  ///< full z whose arm entries are the rest posture
  Weights weights;
  double clearance_margin = 0.03;  ///< [m]

  int K() const { return static_cast<int>(z_init.size()); }
  int n() const { return static_cast<int>(dofs.size()); }
  /// Throws saki::Error naming the field unless sizes, indices and values are consistent.
  void Validate() const;
};

/// The residual-level view of a problem: cost, per-term costs and the Gauss–Newton normal
/// equations in block-banded form. Preallocates everything at construction; Evaluate allocates
/// nothing. It keeps a reference to the problem: goals, times, weights, the view and the margin
/// are read at every evaluation, but the obstacles, body boxes, spheres, dofs and the
/// non-optimised entries of z_init are taken at construction (build a new evaluator after
/// changing those).
class Evaluator {
 public:
  explicit Evaluator(const Problem& problem);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  /// Cost ½‖r(x)‖² at the variables `x` (K·n, sample-major) and its split by term. Terms that
  /// involve only fixed samples are constants and are left out. With `H`
  /// and `g` (sizes from BandedStorage), also accumulates JᵀJ (lower blocks) and Jᵀr — over the
  /// free samples only: the blocks of the fixed prefix's columns and its entries of g are neither
  /// written nor cleared.
  double Evaluate(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term,
                  std::vector<Eigen::MatrixXd>* H = nullptr, Eigen::VectorXd* g = nullptr);

  /// With `split`, evaluations of a problem with at least 32 free samples are split in two halves
  /// (the rows whose last sample is before a split sample, chosen from the problem so that the
  /// halves' work is about equal, and the others), the second
  /// on a process-wide worker thread while this one computes the first. The halves' sums are
  /// added in a fixed order, so the numbers do not depend on whether a worker did the second half
  /// (when it is busy with another evaluator's, asleep, absent on a single core or turned off by
  /// SAKI_SOLVER_THREADS=1 in the environment, this thread computes both); they differ from an
  /// unsplit evaluation's by rounding. Off by default. Allocates on the first call that turns it
  /// on.
  void SplitEvaluations(bool split);

  /// The full residual vector and dense Jacobian (for tests against finite differences; slow and
  /// allocating). Rows are the residuals in a fixed order whatever their activity.
  void DenseResidual(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J);

  /// For solvers that take residual blocks (the Ceres benchmark peer): the residual rows whose
  /// last sample is k — every row involves samples k − 2 … k at most — emitted whatever their
  /// activity, so their number is fixed. `x[j]` are the variables of sample max(0, k − 2) + j;
  /// `jacobians[j]` (row-major rows × n, or null) receive d(rows)/d(x[j]). Not thread-safe.
  int WindowRows(int k);
  void EvaluateWindow(int k, const double* const* x, double* residuals, double** jacobians);

  /// x for the full configurations z (K of them), and back.
  Eigen::VectorXd Pack(const std::vector<Eigen::VectorXd>& z) const;
  void Unpack(const Eigen::VectorXd& x, std::vector<Eigen::VectorXd>* z) const;

  /// Index of block (i, j), i ≥ j, i − j ≤ 2, in the banded storage.
  static int BlockIndex(int i, int j) { return 3 * j + (i - j); }
  int num_blocks() const { return 3 * problem_.K(); }

  const Problem& problem() const { return problem_; }

 private:
  struct Row;         // one residual row's sink (defined in the .cc)
  struct WindowSink;  // the rows of one window, for EvaluateWindow
  template <class Sink>
  double Run(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term, Sink& sink);

  // Evaluations of long problems are split in two at sample split_: the rows whose last sample
  // is before it here, the others by helper_ (an evaluator of the same problem with its own
  // workspace) on a second thread when one is free — or here after the first half, which gives
  // the same numbers. See Evaluate.
  Evaluator(const Problem& problem, const Evaluator* parent);  // parent: for the helper
  double RunSecondHalf(const Eigen::VectorXd& x, std::array<double, kTermCount>* per_term,
                       std::vector<Eigen::MatrixXd>* H, Eigen::VectorXd* g);
  int split_ = -1;
  bool split_enabled_ = false;
  std::unique_ptr<Evaluator> helper_;
  std::vector<Eigen::MatrixXd> shared_H_;  // the second half's blocks of columns split_ − 2, − 1
  Eigen::VectorXd shared_g_;               // and its entries of g for those samples

  struct BoxCache {  // a box with its rotation matrix and bounding radius
    explicit BoxCache(const Box& box);
    double Distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const;
    Eigen::Matrix3d R;
    Eigen::Vector3d center, half_size;
    double bound;
    unsigned ignore_groups;
    int first_sample, last_sample;
    double extra_margin;
    unsigned extra_margin_groups;
  };

  const Problem& problem_;
  // ≥ 0: emit only the rows whose last sample is in [window_lo_, window_hi_)
  int window_lo_ = -1, window_hi_ = -1;
  Eigen::VectorXd window_x_;  // full variables for window evaluations
  std::vector<BoxCache> obstacles_, body_boxes_;
  std::vector<char> arm_moves_;     // per sphere
  std::vector<int> column_of_z_;    // z index → variable column (−1 if not optimised)
  std::vector<Eigen::VectorXd> z_;  // workspace: full configuration per sample
  // Sphere bodies that an optimised arm joint moves, in sphere order, posed by the kinematics
  // at each sample; the others are rigid in the base frame at each sample.
  std::vector<robot::FrameIndex> moving_bodies_;
  std::vector<int> sphere_body_of_;  // per sphere: index into moving_bodies_, or −1 if rigid
  // K × spheres: a rigid sphere's centre in the base frame (shared with the helper)
  std::shared_ptr<const std::vector<Eigen::Vector3d>> rigid_c_B_;
  // Per sample and cluster (K × clusters): a rigid cluster's mean sphere centre in the base frame
  // (the mean of its rows of rigid_c_B_); unused for a moving body's.
  std::shared_ptr<const std::vector<Eigen::Vector3d>> rigid_mean_B_;
  std::vector<core::SE3> body_X_;          // per moving body: its pose at the sample
  std::vector<Eigen::Vector3d> sphere_c_;  // centre, world
  std::vector<Eigen::MatrixXd> sphere_J_;  // 3 × n centre Jacobian, computed on first use
  std::vector<char> sphere_J_ready_;
  // Broad phase: the spheres of one body (a cluster, consecutive since they are sorted by body)
  // move rigidly together, so a cluster's centre is the mean of its spheres' and a bound in its
  // frame holds at every sample. A sphere is tested against an obstacle, and a pair of spheres of
  // the two arms against each other, only when their clusters' bounds come within the margin;
  // rows keep their order, so the results are those of testing every one. (324 arm pairs and
  // 108 spheres since the finger pads, 2026-12-23; 64 and 88 before.)
  std::vector<SphereCluster> clusters_;
  std::vector<int> cluster_of_;  // per sphere
  // Runs of consecutive self pairs on one cluster pair: [begin, end) and that cluster pair.
  struct PairRun {
    int begin = 0, end = 0, cluster_pair = 0;
  };
  std::vector<PairRun> pair_runs_;
  std::vector<std::array<int, 2>> cluster_pairs_;
  std::vector<char> cluster_pair_near_;     // per cluster pair, at the sample
  std::vector<int> active_boxes_;           // the obstacles whose samples include the sample
  std::vector<Eigen::Vector3d> cluster_c_;  // per cluster, at the sample
  std::vector<int> cluster_near_boxes_;     // per cluster: its near active obstacles (a), …
  std::vector<int> cluster_near_count_;     // … and how many, at the sample
  std::vector<char> cluster_body_near_;     // per cluster × body box, at the sample
  std::vector<char> cluster_needed_;        // per cluster: near anything, at the sample
  std::vector<int> cluster_body_;           // per cluster: its moving body, or -1 (rigid)
  std::vector<char> cluster_against_body_;  // per cluster: has spheres checked against body boxes
  robot::Jacobian J_frame_;
  Eigen::MatrixXd Jr_;  // workspace rows × n for one residual block
};

}  // namespace saki::wholebody

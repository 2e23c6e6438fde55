#pragma once

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wholebody/problem.h"

namespace saki::wholebody {

/// Factorisation and solution of a symmetric positive-definite block-banded system with K
/// diagonal blocks of size n and two sub-diagonals of blocks (the lower blocks, stored as
/// Evaluator::BlockIndex orders them: (k, k), (k + 1, k), (k + 2, k)). Only the lower triangle of
/// the diagonal blocks is read. Allocates nothing after construction.
class BandedCholesky {
 public:
  BandedCholesky(int K, int n);
  /// Factors `blocks` in place (they become the Cholesky factor's blocks). False if a pivot block
  /// is not positive definite.
  ///
  /// With `first` > 0 only the block columns from `first` on are factored: the blocks of the two
  /// columns before it that reach rows ≥ `first` ((first, first − 1), (first + 1, first − 1),
  /// (first, first − 2)) must already hold the factor's values (or be zero). This refactors the
  /// trailing part after a change confined to samples ≥ `first`, or skips a decoupled prefix.
  bool Factor(std::vector<Eigen::MatrixXd>* blocks, int first = 0) const;
  /// Factors block columns [begin, end) only, as Factor does from `begin` (the blocks of the
  /// columns after them keep the values they have: the Schur complement's is what remains). The
  /// samples before `lo` (≤ begin) are decoupled: their blocks reaching rows ≥ `lo` are zero and
  /// not read (a fixed prefix; with Factor, every block before `first` is read).
  bool FactorRange(std::vector<Eigen::MatrixXd>* blocks, int begin, int end, int lo = 0) const;
  /// Solves (L Lᵀ) x = b in place with the factored blocks. With `first` > 0 the samples before
  /// `first` are taken as decoupled from the rest (their blocks are not read) and their entries of
  /// b are left as they are.
  void Solve(const std::vector<Eigen::MatrixXd>& L, Eigen::VectorXd* b, int first = 0) const;
  /// The two halves of Solve over samples [begin, end) of x (K·n entries): the forward one, L y =
  /// b, with the couplings to samples ≥ `lo` before `begin` taken in; the backward one, Lᵀ x = y,
  /// with the samples after `end` (up to K) already solved.
  void Forward(const std::vector<Eigen::MatrixXd>& L, int lo, int begin, int end, double* x) const;
  void Backward(const std::vector<Eigen::MatrixXd>& L, int begin, int end, double* x) const;

 private:
  int K_, n_;
};

struct SolverOptions {
  int max_iterations = 100;
  /// Stop when an accepted step decreases the cost by less than this fraction (what Ceres calls
  /// function_tolerance; its default there is 1e-6, why 1e-3 here: docs/wholebody.md).
  double function_tolerance = 1e-3;
  double gradient_tolerance = 1e-10;  ///< stop when the projected gradient's max norm is below
  double step_tolerance = 1e-8;       ///< stop when the step's max norm is below this
  double initial_lambda = 1e-4;       ///< Levenberg–Marquardt damping (relative to diag(JᵀJ))
  /// Start with the damping (and its growth factor) that this many rejected first trials would
  /// leave, without making them (SolveOptions::path_presumed_rejections: a cold path solve's
  /// first trials are nearly always rejected).
  int presumed_rejections = 0;
  bool log = false;  ///< one line per iteration on stderr
  /// After a second rejected trial in a row, stop when the cost along that trial step, fitted by
  /// a parabola (its value and slope at the start, its value at the trial), falls by less than
  /// function_tolerance at the fit's minimiser (docs/wholebody.md, "the tail of a solve").
  bool stop_on_fitted_decrease = true;
  /// Split each evaluation over two threads (Evaluator::SplitEvaluations) when the solve may take
  /// more than two iterations. The numbers do not depend on the threads the machine has; they
  /// differ from an unsplit solve's by rounding.
  bool parallel = true;
};

/// What a solve did.
struct SolverReport {
  bool converged = false;
  std::string reason;  ///< why it stopped
  int iterations = 0;
  double initial_cost = 0, final_cost = 0;
  std::array<double, kTermCount> cost{};  ///< final cost per term
  /// cost only: trial steps expected to end the solve (the last iteration's, or a predicted
  /// decrease below the tolerance)
  int cost_evaluations = 0;
  /// cost and normal equations: the start, the other trial steps, and the point of an accepted
  /// cost-only trial when the solve goes on after all
  int jacobian_evaluations = 0;
  int factorizations = 0;  ///< banded Cholesky factorizations
  double seconds = 0;
};

/// Bound-constrained Levenberg–Marquardt on the block-banded normal equations: variables at a
/// bound whose gradient points outward are held (active set); variables the step would carry past
/// a bound are put on it and held while the rest is solved again (up to four rounds), and
/// acceptance uses the gain ratio of the resulting step. Fixed samples never move.
/// All workspace is allocated at construction: Solve allocates nothing per iteration.
class BandedSolver {
 public:
  explicit BandedSolver(const Problem& problem);

  /// Minimises from `x` (K·n, sample-major; entries of fixed samples are kept bit for bit).
  /// Variables outside their bounds are first projected onto them.
  SolverReport Solve(Eigen::VectorXd* x, const SolverOptions& options = {});

  Evaluator& evaluator() { return evaluator_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

 private:
  // y = H p with the banded lower blocks of H_, over the free samples (p is zero on the fixed
  // prefix; y is set to zero there).
  void Multiply(const Eigen::VectorXd& p, Eigen::VectorXd* y) const;
  // Copies H_'s blocks of column k into L_ with the damping on the diagonal block.
  void LoadColumn(int k, double lambda);
  // The damped step into step_ with the active variables held; false if not positive definite.
  bool ComputeStep(const Eigen::VectorXd& x, double lambda, int* factorizations);

  // Two-ended factorization (long problems): the free samples split into a top [fixed, m) and a
  // bottom [m + 2, K) that the two-sample separator {m, m + 1} decouples (the couplings reach
  // two samples). The top is factored from its start in L_, the bottom from the end in M_ (its
  // samples mirrored, r = K − 1 − k, so that the same kernels factor it downward), both at once
  // on two threads; the separator is factored last, in M_'s last two columns. Holds only need
  // the half they fall in refactored (from the top's first new hold, or the bottom's last one),
  // and the separator. The numbers do not depend on the threads that compute them.
  bool FactorTwisted(int top_first, int bottom_first, double lambda);
  void SolveTwisted(Eigen::VectorXd* b);
  void LoadMirrored(int r, double lambda);  // column r of M_ from H_, with the damping
  void HoldMirrored(int r, int i);          // variable i of mirrored sample r held in M_
  void HoldTop(int k, int i,
               bool column);  // variable i of sample k held in L_ (row only if !column)

  Evaluator evaluator_;
  BandedCholesky cholesky_;
  int K_, n_, fixed_;
  Eigen::VectorXd lower_, upper_;                 // per variable, K·n
  std::vector<Eigen::MatrixXd> H_, L_, H_trial_;  // H_trial_, g_trial_: at the trial point
  Eigen::VectorXd g_, g_trial_, step_, x_new_, Hp_, fixed_step_;
  std::vector<char> active_, held_;
  bool twisted_ = false;
  int m_ = 0, Kb_ = 0;              // separator {m_, m_ + 1}; M_ holds samples m_ … K − 1
  BandedCholesky mirrored_{0, 0};   // the kernels over M_ (Kb_ samples)
  std::vector<Eigen::MatrixXd> M_;  // mirrored lower blocks
  Eigen::VectorXd xb_;              // mirrored right-hand side
};

}  // namespace saki::wholebody

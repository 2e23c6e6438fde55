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
  bool Factor(std::vector<Eigen::MatrixXd>* blocks, int first = 0);
  /// Solves (L Lᵀ) x = b in place with the factored blocks. With `first` > 0 the samples before
  /// `first` are taken as decoupled from the rest (their blocks are not read) and their entries of
  /// b are left as they are.
  void Solve(const std::vector<Eigen::MatrixXd>& L, Eigen::VectorXd* b, int first = 0) const;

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
  bool log = false;                   ///< one line per iteration on stderr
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

  Evaluator evaluator_;
  BandedCholesky cholesky_;
  int K_, n_, fixed_;
  Eigen::VectorXd lower_, upper_;                 // per variable, K·n
  std::vector<Eigen::MatrixXd> H_, L_, H_trial_;  // H_trial_, g_trial_: at the trial point
  Eigen::VectorXd g_, g_trial_, step_, x_new_, Hp_, fixed_step_;
  std::vector<char> active_, held_;
};

}  // namespace saki::wholebody

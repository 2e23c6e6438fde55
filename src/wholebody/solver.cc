#include "wholebody/solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "wholebody/worker.h"

namespace saki::wholebody {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// --- banded Cholesky -----------------------------------------------------------------------------

BandedCholesky::BandedCholesky(int K, int n) : K_(K), n_(n) {}

namespace {

// Plain-loop kernels for n × n blocks: at these sizes they beat Eigen's blocked products. Column-
// major, lower triangles where it says so. N > 0 fixes n at compile time (the loops unroll and
// vectorise: the one-arm and two-arm sizes, 10 and 17); N = 0 takes n at run time.
template <int N>
constexpr int Size(int n) {
  if constexpr (N > 0) {
    return N;
  } else {
    return n;
  }
}

// lower(D) −= A Aᵀ (inner loops run down columns: contiguous, vectorised).
template <int N>
void SubtractLowerAAt(double* D, const double* A, int n_runtime) {
  const int n = Size<N>(n_runtime);
  for (int j = 0; j < n; ++j) {
    double* Dj = D + j * n;
    for (int r = 0; r < n; ++r) {
      const double* Ar = A + r * n;
      const double a = Ar[j];
      for (int i = j; i < n; ++i) Dj[i] -= Ar[i] * a;
    }
  }
}

// S −= A Bᵀ
template <int N>
void SubtractABt(double* S, const double* A, const double* B, int n_runtime) {
  const int n = Size<N>(n_runtime);
  for (int j = 0; j < n; ++j) {
    double* Sj = S + j * n;
    for (int r = 0; r < n; ++r) {
      const double* Ar = A + r * n;
      const double b = B[r * n + j];
      for (int i = 0; i < n; ++i) Sj[i] -= Ar[i] * b;
    }
  }
}

// In-place Cholesky of lower(D) (right-looking); false unless positive definite.
template <int N>
bool CholeskyInPlace(double* d, int n_runtime) {
  const int n = Size<N>(n_runtime);
  for (int j = 0; j < n; ++j) {
    double* Dj = d + j * n;
    const double pivot = Dj[j];
    if (!(pivot > 0) || !std::isfinite(pivot)) return false;
    const double l = std::sqrt(pivot), inv = 1.0 / l;
    Dj[j] = l;
    for (int i = j + 1; i < n; ++i) Dj[i] *= inv;
    for (int c = j + 1; c < n; ++c) {  // trailing update of column c
      double* Dc = d + c * n;
      const double f = Dj[c];
      for (int i = c; i < n; ++i) Dc[i] -= Dj[i] * f;
    }
  }
  return true;
}

// S ← S L⁻ᵀ with L = lower(D): column j of the result is (S_j − Σ_{r<j} X_r L_jr) / L_jj.
template <int N>
void SolveRightLowerTransposed(const double* L, double* S, int n_runtime) {
  const int n = Size<N>(n_runtime);
  for (int j = 0; j < n; ++j) {
    double* Sj = S + j * n;
    for (int r = 0; r < j; ++r) {
      const double* Sr = S + r * n;
      const double f = L[r * n + j];
      for (int i = 0; i < n; ++i) Sj[i] -= Sr[i] * f;
    }
    const double inv = 1.0 / L[j * n + j];
    for (int i = 0; i < n; ++i) Sj[i] *= inv;
  }
}

// Block columns [first, end) of the factor of a matrix with K block rows; the columns before
// `lo` are decoupled (their blocks are zero and not read).
template <int N>
bool FactorBlocks(std::vector<MatrixXd>& B, int K, int n_runtime, int first, int end, int lo) {
  const int n = Size<N>(n_runtime);
  auto at = [&](int i, int j) { return B[Evaluator::BlockIndex(i, j)].data(); };
  for (int k = first; k < end; ++k) {
    double* D = at(k, k);
    if (k - 1 >= lo) SubtractLowerAAt<N>(D, at(k, k - 1), n);
    if (k - 2 >= lo) SubtractLowerAAt<N>(D, at(k, k - 2), n);
    if (!CholeskyInPlace<N>(D, n)) return false;
    // L_{k+1,k} = (S − L_{k+1,k−1} L_{k,k−1}ᵀ) L_kk⁻ᵀ; L_{k+2,k} = S L_kk⁻ᵀ.
    if (k + 1 < K) {
      double* S = at(k + 1, k);
      if (k - 1 >= lo) SubtractABt<N>(S, at(k + 1, k - 1), at(k, k - 1), n);
      SolveRightLowerTransposed<N>(D, S, n);
    }
    if (k + 2 < K) SolveRightLowerTransposed<N>(D, at(k + 2, k), n);
  }
  return true;
}

// The factorization for a block size fixed at compile time: each output column is accumulated in
// a local array (registers, at these sizes) and stored once — the kernels above must reload and
// store it for every term, since the output might alias an input. A diagonal block is factored
// left-looking with its two updates fused in, an off-diagonal block gets its update and its
// triangular solve in one pass. Every entry takes its terms in the same order as above, so the
// factors are the same bit for bit. Measured: K = 102, n = 10: 103 → 71 µs.

// acc −= Σ_{r < count} A_r B(j, r): the products of columns of A with row j of B, in r order.
template <int N>
void SubtractProducts(double* acc, const double* A, const double* B, int j, int count) {
  for (int r = 0; r < count; ++r) {
    const double b = B[r * N + j];
    for (int i = 0; i < N; ++i) acc[i] -= A[r * N + i] * b;
  }
}

// D ← chol(D − A1 A1ᵀ − A2 A2ᵀ) (lower; A1, A2 may be null); false unless positive definite.
// Whole columns are computed (vector-wide); only their lower parts are stored.
template <int N>
bool FactorDiagonalFixed(double* D, const double* A1, const double* A2) {
  double acc[N];
  for (int j = 0; j < N; ++j) {
    double* Dj = D + j * N;
    std::copy(Dj, Dj + N, acc);
    if (A1 != nullptr) SubtractProducts<N>(acc, A1, A1, j, N);
    if (A2 != nullptr) SubtractProducts<N>(acc, A2, A2, j, N);
    SubtractProducts<N>(acc, D, D, j, j);
    const double pivot = acc[j];
    if (!(pivot > 0) || !std::isfinite(pivot)) return false;
    const double l = std::sqrt(pivot), inv = 1.0 / l;
    Dj[j] = l;
    for (int i = j + 1; i < N; ++i) Dj[i] = acc[i] * inv;
  }
  return true;
}

// S ← (S − A Bᵀ) L⁻ᵀ with L = lower(L) (A, B null: S ← S L⁻ᵀ).
template <int N>
void FactorOffDiagonalFixed(double* S, const double* A, const double* B, const double* L) {
  double acc[N];
  for (int j = 0; j < N; ++j) {
    double* Sj = S + j * N;
    std::copy(Sj, Sj + N, acc);
    if (A != nullptr) SubtractProducts<N>(acc, A, B, j, N);
    SubtractProducts<N>(acc, S, L, j, j);
    const double inv = 1.0 / L[j * N + j];
    for (int i = 0; i < N; ++i) Sj[i] = acc[i] * inv;
  }
}

template <int N>
bool FactorBlocksFixed(std::vector<MatrixXd>& B, int K, int first, int end, int lo) {
  auto at = [&](int i, int j) { return B[Evaluator::BlockIndex(i, j)].data(); };
  for (int k = first; k < end; ++k) {
    double* D = at(k, k);
    if (!FactorDiagonalFixed<N>(D, k - 1 >= lo ? at(k, k - 1) : nullptr,
                                k - 2 >= lo ? at(k, k - 2) : nullptr)) {
      return false;
    }
    if (k + 1 < K) {
      FactorOffDiagonalFixed<N>(at(k + 1, k), k - 1 >= lo ? at(k + 1, k - 1) : nullptr,
                                k - 1 >= lo ? at(k, k - 1) : nullptr, D);
    }
    if (k + 2 < K) FactorOffDiagonalFixed<N>(at(k + 2, k), nullptr, nullptr, D);
  }
  return true;
}

// The solve for a block size fixed at compile time: Eigen's fixed-size products for the
// off-diagonal blocks (its vectorised dot products for the transposed ones), the forward
// triangular solve by columns (contiguous updates), the backward one by dot products. Measured:
// K = 102, n = 10: 29 → 23.5 µs; K = 200, n = 17: 125 → 95 µs against the plain loops below
// (which serve other sizes).
// Fixed-size views of the factor's blocks and of x's samples.
template <int N>
struct FixedView {
  using M = Eigen::Matrix<double, N, N>;
  using V = Eigen::Matrix<double, N, 1>;
  const std::vector<MatrixXd>& B;
  double* x;
  Eigen::Map<const M> at(int i, int j) const {
    return Eigen::Map<const M>(B[Evaluator::BlockIndex(i, j)].data());
  }
  Eigen::Map<V> seg(int k) const { return Eigen::Map<V>(x + k * N); }
};

template <int N>
void ForwardFixed(const std::vector<MatrixXd>& B, int lo, int begin, int end, double* x) {
  const FixedView<N> f{B, x};
  for (int k = begin; k < end; ++k) {  // forward: L y = b
    auto y = f.seg(k);
    if (k - 1 >= lo) y.noalias() -= f.at(k, k - 1) * f.seg(k - 1);
    if (k - 2 >= lo) y.noalias() -= f.at(k, k - 2) * f.seg(k - 2);
    const auto L = f.at(k, k);
    for (int r = 0; r < N; ++r) {  // column by column: contiguous updates
      y[r] /= L(r, r);
      for (int i = r + 1; i < N; ++i) y[i] -= L(i, r) * y[r];
    }
  }
}

template <int N>
void BackwardFixed(const std::vector<MatrixXd>& B, int K, int begin, int end, double* x) {
  const FixedView<N> f{B, x};
  for (int k = end - 1; k >= begin; --k) {  // backward: Lᵀ x = y
    auto v = f.seg(k);
    if (k + 1 < K) v.noalias() -= f.at(k + 1, k).transpose() * f.seg(k + 1);
    if (k + 2 < K) v.noalias() -= f.at(k + 2, k).transpose() * f.seg(k + 2);
    const auto L = f.at(k, k);
    for (int i = N - 1; i >= 0; --i) {
      const int m = N - 1 - i;
      v[i] = (v[i] - L.col(i).tail(m).dot(v.tail(m))) / L(i, i);
    }
  }
}

// Any block size.
void ForwardBlocks(const std::vector<MatrixXd>& B, int n, int lo, int begin, int end, double* x) {
  auto at = [&](int i, int j) { return B[Evaluator::BlockIndex(i, j)].data(); };
  for (int k = begin; k < end; ++k) {  // forward: L y = b
    double* y = x + k * n;
    for (int d = 1; d <= 2 && k - d >= lo; ++d) {
      const double* A = at(k, k - d);
      const double* v = x + (k - d) * n;
      for (int c = 0; c < n; ++c) {
        for (int i = 0; i < n; ++i) y[i] -= A[c * n + i] * v[c];
      }
    }
    const double* L = at(k, k);
    for (int i = 0; i < n; ++i) {
      double sum = y[i];
      for (int r = 0; r < i; ++r) sum -= L[r * n + i] * y[r];
      y[i] = sum / L[i * n + i];
    }
  }
}

void BackwardBlocks(const std::vector<MatrixXd>& B, int K, int n, int begin, int end, double* x) {
  auto at = [&](int i, int j) { return B[Evaluator::BlockIndex(i, j)].data(); };
  for (int k = end - 1; k >= begin; --k) {  // backward: Lᵀ x = y
    double* v = x + k * n;
    for (int d = 1; d <= 2 && k + d < K; ++d) {
      const double* A = at(k + d, k);
      const double* w = x + (k + d) * n;
      for (int c = 0; c < n; ++c) {
        double sum = 0;
        for (int i = 0; i < n; ++i) sum += A[c * n + i] * w[i];
        v[c] -= sum;
      }
    }
    const double* L = at(k, k);
    for (int i = n - 1; i >= 0; --i) {
      double sum = v[i];
      for (int r = i + 1; r < n; ++r) sum -= L[i * n + r] * v[r];
      v[i] = sum / L[i * n + i];
    }
  }
}

}  // namespace

bool BandedCholesky::Factor(std::vector<MatrixXd>* blocks, int first) const {
  return FactorRange(blocks, first, K_);
}

bool BandedCholesky::FactorRange(std::vector<MatrixXd>* blocks, int begin, int end, int lo) const {
  switch (n_) {
    case 10:
      return FactorBlocksFixed<10>(*blocks, K_, begin, end, lo);
    case 17:
      return FactorBlocksFixed<17>(*blocks, K_, begin, end, lo);
    default:
      return FactorBlocks<0>(*blocks, K_, n_, begin, end, lo);
  }
}

void BandedCholesky::Solve(const std::vector<MatrixXd>& L, VectorXd* b, int first) const {
  Forward(L, first, first, K_, b->data());
  Backward(L, first, K_, b->data());
}

void BandedCholesky::Forward(const std::vector<MatrixXd>& L, int lo, int begin, int end,
                             double* x) const {
  switch (n_) {
    case 10:
      return ForwardFixed<10>(L, lo, begin, end, x);
    case 17:
      return ForwardFixed<17>(L, lo, begin, end, x);
    default:
      return ForwardBlocks(L, n_, lo, begin, end, x);
  }
}

void BandedCholesky::Backward(const std::vector<MatrixXd>& L, int begin, int end, double* x) const {
  switch (n_) {
    case 10:
      return BackwardFixed<10>(L, K_, begin, end, x);
    case 17:
      return BackwardFixed<17>(L, K_, begin, end, x);
    default:
      return BackwardBlocks(L, K_, n_, begin, end, x);
  }
}

// --- solver --------------------------------------------------------------------------------------

namespace {
// Fewest free samples for the two-ended factorization (BandedSolver::FactorTwisted).
constexpr int kMinTwistedSamples = 32;

// Variable i of sample k held in the lower blocks B of K samples: with `column`, its row and
// column of the diagonal block zero with a unit pivot and its column of the blocks below zero;
// its row of the blocks left of it zero (without `column`, only in the columns before
// `left_before`). Holding it zeroes that row in the factor too (a zero row stays zero under
// right-multiplication by L⁻ᵀ).
void HoldVariable(std::vector<MatrixXd>* B, int K, int k, int i, bool column,
                  int left_before = std::numeric_limits<int>::max()) {
  auto at = [&](int a, int b) -> MatrixXd& { return (*B)[Evaluator::BlockIndex(a, b)]; };
  if (column) {
    MatrixXd& D = at(k, k);
    D.row(i).setZero();
    D.col(i).setZero();
    D(i, i) = 1.0;
    if (k + 1 < K) at(k + 1, k).col(i).setZero();
    if (k + 2 < K) at(k + 2, k).col(i).setZero();
  }
  if (k >= 1 && (column || k - 1 < left_before)) at(k, k - 1).row(i).setZero();
  if (k >= 2 && (column || k - 2 < left_before)) at(k, k - 2).row(i).setZero();
}
}  // namespace

BandedSolver::BandedSolver(const Problem& problem)
    : evaluator_(problem),
      cholesky_(problem.K(), problem.n()),
      K_(problem.K()),
      n_(problem.n()),
      fixed_(problem.fixed_prefix) {
  lower_.resize(K_ * n_);
  upper_.resize(K_ * n_);
  for (int k = 0; k < K_; ++k) {
    for (int i = 0; i < n_; ++i) {
      lower_[k * n_ + i] = problem.model->lower()[problem.dofs[i]];
      upper_[k * n_ + i] = problem.model->upper()[problem.dofs[i]];
    }
  }
  H_.assign(evaluator_.num_blocks(), MatrixXd::Zero(n_, n_));
  L_ = H_;
  H_trial_ = H_;
  g_.setZero(K_ * n_);
  g_trial_.setZero(K_ * n_);
  step_.setZero(K_ * n_);
  x_new_.setZero(K_ * n_);
  Hp_.setZero(K_ * n_);
  active_.assign(K_ * n_, 0);
  held_.assign(K_ * n_, 0);
  fixed_step_.setZero(K_ * n_);
  const int free = K_ - fixed_;
  if (free >= kMinTwistedSamples) {
    m_ = fixed_ + (free - 2) / 2;
    Kb_ = K_ - m_;
    mirrored_ = BandedCholesky(Kb_, n_);
    M_.assign(3 * Kb_, MatrixXd::Zero(n_, n_));
    xb_.setZero(Kb_ * n_);
  }
}

void BandedSolver::Multiply(const VectorXd& p, VectorXd* out) const {
  auto at = [&](int i, int j) -> const MatrixXd& { return H_[Evaluator::BlockIndex(i, j)]; };
  out->head(fixed_ * n_).setZero();
  for (int k = fixed_; k < K_; ++k) {
    auto o = out->segment(k * n_, n_);
    o.noalias() = at(k, k).selfadjointView<Eigen::Lower>() * p.segment(k * n_, n_);
    for (int d = 1; d <= 2; ++d) {
      if (k - d >= fixed_) o.noalias() += at(k, k - d) * p.segment((k - d) * n_, n_);
      if (k + d < K_) o.noalias() += at(k + d, k).transpose() * p.segment((k + d) * n_, n_);
    }
  }
}

void BandedSolver::LoadColumn(int k, double lambda) {
  for (int d = 0; d <= 2 && k + d < K_; ++d) {
    const int b = Evaluator::BlockIndex(k + d, k);
    L_[b] = H_[b];
  }
  MatrixXd& D = L_[Evaluator::BlockIndex(k, k)];
  for (int i = 0; i < n_; ++i) D(i, i) += lambda * std::max(D(i, i), 1e-9);
}

void BandedSolver::LoadMirrored(int r, double lambda) {
  const int k = K_ - 1 - r;
  MatrixXd& D = M_[Evaluator::BlockIndex(r, r)];
  D = H_[Evaluator::BlockIndex(k, k)];
  for (int i = 0; i < n_; ++i) D(i, i) += lambda * std::max(D(i, i), 1e-9);
  // Mirrored row r + d, column r is original row k − d, column k: H_'s block (k, k − d)ᵀ.
  for (int d = 1; d <= 2 && r + d < Kb_; ++d) {
    const double* from = H_[Evaluator::BlockIndex(k, k - d)].data();
    double* to = M_[Evaluator::BlockIndex(r + d, r)].data();
    for (int c = 0; c < n_; ++c) {
      for (int i = 0; i < n_; ++i) to[c * n_ + i] = from[i * n_ + c];
    }
  }
}

void BandedSolver::HoldMirrored(int r, int i) { HoldVariable(&M_, Kb_, r, i, true); }

void BandedSolver::HoldTop(int k, int i, bool column) {
  HoldVariable(&L_, K_, k, i, column, m_);  // a separator sample: only its rows in the top
}

bool BandedSolver::FactorTwisted(int top_first, int bottom_first, double lambda) {
  auto held = [&](int k, int i) { return held_[k * n_ + i] != 0; };
  bool top_ok = true, bottom_ok = true;
  auto top = [&] {
    for (int k = top_first; k < m_; ++k) LoadColumn(k, lambda);
    for (int k = top_first; k < m_; ++k) {
      for (int i = 0; i < n_; ++i) {
        if (held(k, i)) HoldTop(k, i, true);
      }
    }
    top_ok = cholesky_.FactorRange(&L_, top_first, m_, fixed_);
  };
  auto bottom = [&] {
    for (int r = bottom_first; r < Kb_ - 2; ++r) LoadMirrored(r, lambda);
    for (int r = bottom_first; r < Kb_ - 2; ++r) {
      for (int i = 0; i < n_; ++i) {
        if (held(K_ - 1 - r, i)) HoldMirrored(r, i);
      }
    }
    bottom_ok = mirrored_.FactorRange(&M_, bottom_first, Kb_ - 2);
  };
  const bool top_work = top_first < m_, bottom_work = bottom_first < Kb_ - 2;
  if (top_work && bottom_work) {
    internal::RunBoth(top, bottom);
  } else if (top_work) {
    top();
  } else if (bottom_work) {
    bottom();
  }
  if (!top_ok || !bottom_ok) return false;
  // The separator: its two mirrored columns loaded again, its holds applied (on both sides),
  // the top's Schur complement taken off, then factored after the bottom.
  for (int r = Kb_ - 2; r < Kb_; ++r) LoadMirrored(r, lambda);
  for (int k = m_; k < m_ + 2; ++k) {
    for (int i = 0; i < n_; ++i) {
      if (!held(k, i)) continue;
      HoldTop(k, i, false);
      HoldMirrored(K_ - 1 - k, i);
    }
  }
  auto top_block = [&](int a, int b) -> const MatrixXd& { return L_[Evaluator::BlockIndex(a, b)]; };
  auto mir = [&](int a, int b) -> MatrixXd& { return M_[Evaluator::BlockIndex(a, b)]; };
  const int sep_m = Kb_ - 1, sep_m1 = Kb_ - 2;  // mirrored indices of samples m_ and m_ + 1
  const MatrixXd &A = top_block(m_, m_ - 1), &B = top_block(m_, m_ - 2),
                 &C = top_block(m_ + 1, m_ - 1);
  mir(sep_m, sep_m).noalias() -= A * A.transpose();
  mir(sep_m, sep_m).noalias() -= B * B.transpose();
  mir(sep_m1, sep_m1).noalias() -= C * C.transpose();
  mir(sep_m, sep_m1).noalias() -= A * C.transpose();  // row m_, column m_ + 1
  return mirrored_.FactorRange(&M_, Kb_ - 2, Kb_);
}

void BandedSolver::SolveTwisted(VectorXd* b) {
  double* x = b->data();
  double* xb = xb_.data();
  for (int r = 0; r < Kb_; ++r) {
    std::copy_n(x + (K_ - 1 - r) * n_, n_, xb + r * n_);
  }
  auto top_forward = [&] { cholesky_.Forward(L_, fixed_, fixed_, m_, x); };
  auto bottom_forward = [&] { mirrored_.Forward(M_, 0, 0, Kb_ - 2, xb); };
  internal::RunBoth(top_forward, bottom_forward);
  // The separator's right-hand side less the top's part, its forward and backward solves.
  auto top_block = [&](int a, int c) {
    return Eigen::Map<const MatrixXd>(L_[Evaluator::BlockIndex(a, c)].data(), n_, n_);
  };
  auto seg = [&](double* v, int k) { return Eigen::Map<VectorXd>(v + k * n_, n_); };
  seg(xb, Kb_ - 1).noalias() -= top_block(m_, m_ - 1) * seg(x, m_ - 1);
  seg(xb, Kb_ - 1).noalias() -= top_block(m_, m_ - 2) * seg(x, m_ - 2);
  seg(xb, Kb_ - 2).noalias() -= top_block(m_ + 1, m_ - 1) * seg(x, m_ - 1);
  mirrored_.Forward(M_, 0, Kb_ - 2, Kb_, xb);
  mirrored_.Backward(M_, Kb_ - 2, Kb_, xb);
  seg(x, m_) = seg(xb, Kb_ - 1);
  seg(x, m_ + 1) = seg(xb, Kb_ - 2);
  auto top_backward = [&] { cholesky_.Backward(L_, fixed_, m_, x); };
  auto bottom_backward = [&] { mirrored_.Backward(M_, 0, Kb_ - 2, xb); };
  internal::RunBoth(top_backward, bottom_backward);
  for (int r = 0; r < Kb_ - 2; ++r) {
    std::copy_n(xb + r * n_, n_, x + (K_ - 1 - r) * n_);
  }
}

bool BandedSolver::ComputeStep(const VectorXd& x, double lambda, int* factorizations) {
  const int N = K_ * n_;
  // Variables that would leave their bounds are put on them and held there; the others are
  // solved again with those steps fixed (a few rounds), so that the step is a minimiser of the
  // model over the face it lands on rather than a clipped one.
  for (int j = 0; j < N; ++j) {
    held_[j] = active_[j];
    fixed_step_[j] = 0;
  }
  // The fixed prefix is decoupled from the free samples (its variables are held): the factor
  // starts at the first free sample and never reads the blocks coupling it to the prefix.
  // After a round that put new variables on bounds, only the factor's columns from the first
  // sample with a new hold are recomputed: holding variable i of sample k zeroes row i of the
  // factor's blocks left of column k (right-multiplication by L⁻ᵀ keeps a zero row zero), and
  // leaves the columns before k − 2 as they were.
  int first = fixed_;
  // The two-ended factorization's first columns to factor: the top's, and the bottom's (mirrored).
  int top_first = fixed_, bottom_first = 0;
  constexpr int kRounds = 4;
  for (int round = 0; round < kRounds; ++round) {
    if (twisted_) {
      if (!FactorTwisted(top_first, bottom_first, lambda)) return false;
    } else {
      for (int k = first; k < K_; ++k) LoadColumn(k, lambda);
      for (int k = first; k < K_; ++k) {
        for (int i = 0; i < n_; ++i) {
          if (held_[k * n_ + i]) HoldVariable(&L_, K_, k, i, true);
        }
      }
      if (!cholesky_.FactorRange(&L_, first, K_, fixed_)) return false;
    }
    ++*factorizations;
    // Right-hand side −(g + H d) on the free variables, d the held steps (damping does not act
    // on held variables). In the first round every held step is zero.
    if (round == 0) {
      for (int j = 0; j < N; ++j) step_[j] = held_[j] ? 0.0 : -g_[j];
    } else {
      Multiply(fixed_step_, &Hp_);
      for (int j = 0; j < N; ++j) step_[j] = held_[j] ? 0.0 : -(g_[j] + Hp_[j]);
    }
    if (twisted_) {
      SolveTwisted(&step_);
    } else {
      cholesky_.Solve(L_, &step_, fixed_);
    }
    int first_hit = K_, last_hit = -1, first_top_hit = K_;
    for (int j = fixed_ * n_; j < N; ++j) {
      if (held_[j]) {
        step_[j] = fixed_step_[j];
        continue;
      }
      const double target = x[j] + step_[j];
      if (target < lower_[j] || target > upper_[j]) {
        first_hit = std::min(first_hit, j / n_);
        last_hit = std::max(last_hit, j / n_);
        if (j / n_ < m_) first_top_hit = std::min(first_top_hit, j / n_);
        held_[j] = 1;
        fixed_step_[j] = (target < lower_[j] ? lower_[j] : upper_[j]) - x[j];
      }
    }
    if (first_hit == K_) break;
    first = first_hit;
    top_first = std::min(first_top_hit, m_);
    bottom_first = last_hit >= m_ + 2 ? K_ - 1 - last_hit : Kb_ - 2;
  }
  return true;
}

SolverReport BandedSolver::Solve(VectorXd* x_inout, const SolverOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  SAKI_THROW_UNLESS(options.presumed_rejections >= 0 && options.presumed_rejections <= 30,
                    "BandedSolver::Solve: SolverOptions::presumed_rejections " +
                        std::to_string(options.presumed_rejections) + " outside [0, 30]");
  VectorXd& x = *x_inout;
  const int N = K_ * n_;
  for (int j = fixed_ * n_; j < N; ++j) x[j] = std::clamp(x[j], lower_[j], upper_[j]);
  SolverReport report;
  std::array<double, kTermCount> per_term;
  // A solve of a few iterations (the one-iteration replan) evaluates too little to repay the
  // hand-over to the worker thread: measured on the warm benchmark, 0.68 → 0.73 ms mean.
  const bool parallel = options.parallel && options.max_iterations > 2;
  evaluator_.SplitEvaluations(parallel);
  // The two-ended factorization with the evaluations split: the worker is then awake (handed a
  // half evaluation every few hundred microseconds); for a solve of one or two iterations it would
  // be asleep, and one thread does the two-ended factorization slower than the plain one.
  twisted_ = parallel && Kb_ > 0;
  double cost = evaluator_.Evaluate(x, &per_term, &H_, &g_);
  report.jacobian_evaluations = 1;
  report.initial_cost = cost;
  if (options.log) {
    std::fprintf(stderr, "  start          cost %.6e:", cost);
    for (int i = 0; i < kTermCount; ++i) {
      if (per_term[i] > 0)
        std::fprintf(stderr, " %s %.3g", TermName(static_cast<Term>(i)), per_term[i]);
    }
    std::fprintf(stderr, "\n");
  }
  double lambda = options.initial_lambda, nu = 2.0;
  for (int i = 0; i < options.presumed_rejections; ++i) {  // as a rejected trial leaves them
    lambda *= nu;
    nu *= 2;
  }
  int it = 0;
  for (; it < options.max_iterations; ++it) {
    // Active set and projected gradient.
    double projected_gradient = 0;
    for (int j = 0; j < N; ++j) {
      const bool fixed = j < fixed_ * n_;
      const bool at_lower = x[j] <= lower_[j] && g_[j] > 0;
      const bool at_upper = x[j] >= upper_[j] && g_[j] < 0;
      active_[j] = fixed || at_lower || at_upper;
      if (!active_[j]) projected_gradient = std::max(projected_gradient, std::abs(g_[j]));
    }
    if (projected_gradient < options.gradient_tolerance) {
      report.converged = true;
      report.reason = "projected gradient below tolerance";
      break;
    }
    bool accepted = false;
    bool rejected_before = false;
    while (!accepted) {
      if (!ComputeStep(x, lambda, &report.factorizations)) {
        lambda *= nu;
        nu *= 2;
        if (lambda > 1e12) break;
        continue;
      }
      // The last round's step may still leave a bound: project it (rare; the gain ratio judges).
      for (int j = 0; j < N; ++j) {
        x_new_[j] = j < fixed_ * n_ ? x[j] : std::clamp(x[j] + step_[j], lower_[j], upper_[j]);
        step_[j] = x_new_[j] - x[j];
      }
      const double step_norm = step_.lpNorm<Eigen::Infinity>();
      if (step_norm < options.step_tolerance) {
        report.converged = true;
        report.reason = "step below tolerance";
        break;
      }
      Multiply(step_, &Hp_);
      const double predicted = -(g_.dot(step_) + 0.5 * step_.dot(Hp_));
      std::array<double, kTermCount> new_terms;
      // When another iteration will likely follow, the trial point's normal equations come with
      // its cost (one pass instead of a cost pass and, once accepted, a second pass with the
      // Jacobians: the kinematics dominate both). Not for the last iteration, nor when the model
      // predicts a decrease below the stopping tolerance (the solve then ends with this step).
      const bool model_says_done = predicted < options.function_tolerance * std::max(cost, 1e-300);
      // (A step the model does not expect to lower the cost at all is not the same: more damping
      // turns it toward the gradient, which does.)
      const bool small_but_downhill = predicted > 0 && model_says_done;
      const bool with_normal_equations =
          it + 1 < options.max_iterations && !model_says_done && !rejected_before;
      const double new_cost = with_normal_equations
                                  ? evaluator_.Evaluate(x_new_, &new_terms, &H_trial_, &g_trial_)
                                  : evaluator_.Evaluate(x_new_, &new_terms);
      ++(with_normal_equations ? report.jacobian_evaluations : report.cost_evaluations);
      const double actual = cost - new_cost;
      const double rho = predicted > 0 ? actual / predicted : -1.0;
      if (rho > 1e-4 && actual > 0) {
        x.swap(x_new_);
        const double previous = cost;
        cost = new_cost;
        per_term = new_terms;
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu = 2.0;
        accepted = true;
        if (options.log) {
          std::fprintf(stderr, "  iteration %3d  cost %.6e  lambda %.2e  rho %.3f  |step| %.2e\n",
                       it, cost, lambda, rho, step_norm);
        }
        if (with_normal_equations) {
          H_.swap(H_trial_);
          g_.swap(g_trial_);
        }
        if (previous - cost < options.function_tolerance * std::max(previous, 1e-300)) {
          report.converged = true;
          report.reason = "relative cost decrease below tolerance";
        } else if (!with_normal_equations && it + 1 < options.max_iterations) {
          evaluator_.Evaluate(x, &per_term, &H_, &g_);
          ++report.jacobian_evaluations;
        }
      } else {
        if (options.log) {
          std::fprintf(stderr,
                       "    rejected     lambda %.2e  rho %.3f  predicted %.3e  actual %.3e\n",
                       lambda, rho, predicted, actual);
        }
        if (small_but_downhill) {
          // Even the model's decrease is below the tolerance, and more damping only shrinks it:
          // an accepted step would end the solve, so the search for one is not worth its
          // factorizations and evaluations.
          report.converged = true;
          report.reason = "predicted cost decrease below tolerance";
          break;
        }
        // The cost along the rejected step, fitted by a parabola through f(0), f'(0) = g·step
        // and f(1), falls by at most slope²/(4·curvature) at its minimiser. When even that is
        // below the tolerance after a second rejection in a row, the step runs into a term the
        // model does not see (a clearance hinge beyond the point): more damping shrinks the
        // step toward the gradient, and an accepted one would end the solve anyway.
        if (rejected_before && options.stop_on_fitted_decrease) {
          const double slope = g_.dot(step_);
          const double curvature = (new_cost - cost) - slope;
          if (slope < 0 && curvature > 0 &&
              slope * slope / (4 * curvature) <
                  options.function_tolerance * std::max(cost, 1e-300)) {
            report.converged = true;
            report.reason = "fitted cost decrease along the rejected step below tolerance";
            break;
          }
        }
        lambda *= nu;
        nu *= 2;
        rejected_before = true;
        if (lambda > 1e12) break;
      }
    }
    if (report.converged) {
      ++it;
      break;
    }
    if (!accepted) {
      report.reason = "no further decrease (damping at its limit)";
      report.converged = true;  // a stationary point to the solver's precision
      break;
    }
  }
  if (!report.converged && report.reason.empty()) report.reason = "iteration limit reached";
  report.iterations = it;
  report.final_cost = cost;
  report.cost = per_term;
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

}  // namespace saki::wholebody

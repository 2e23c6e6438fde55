#include "wholebody/retime.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace saki::wholebody {

using Eigen::VectorXd;

namespace {

constexpr double kPause = 1e-3;  // [s] a zero-length segment: a pause at rest

void CheckInput(const std::vector<VectorXd>& q, const VectorXd& vmax, const VectorXd& amax,
                const VectorXd& v0) {
  SAKI_THROW_UNLESS(q.size() >= 2,
                    "retime: needs at least two waypoints, has " + std::to_string(q.size()));
  const int d = static_cast<int>(vmax.size());
  SAKI_THROW_UNLESS(d >= 1 && amax.size() == d && v0.size() == d,
                    "retime: limits and start velocity must have the waypoints' size");
  for (int j = 0; j < d; ++j) {
    SAKI_THROW_UNLESS(
        std::isfinite(vmax[j]) && vmax[j] > 0 && std::isfinite(amax[j]) && amax[j] > 0,
        "retime: limits must be positive and finite (coordinate " + std::to_string(j) + ")");
    SAKI_THROW_UNLESS(std::isfinite(v0[j]) && std::abs(v0[j]) <= vmax[j] * (1 + 1e-9),
                      "retime: start velocity " + std::to_string(v0[j]) + " of coordinate " +
                          std::to_string(j) + " exceeds its limit " + std::to_string(vmax[j]));
  }
  for (std::size_t i = 0; i < q.size(); ++i) {
    SAKI_THROW_UNLESS(q[i].size() == d && q[i].allFinite(),
                      "retime: waypoint " + std::to_string(i) + " must have " + std::to_string(d) +
                          " finite entries");
  }
}

// The C¹ path through the waypoints: knots u (time at full speed), tangents and second
// derivatives (the average of the two one-sided Hermite second derivatives) at the knots.
struct Path {
  std::vector<double> du;     // N − 1
  std::vector<VectorXd> d;    // dq/du at the knots
  std::vector<VectorXd> dd;   // d²q/du² at the knots: the end of the segment before
  std::vector<VectorXd> dd2;  // and the start of the segment after
};

// With a moving start (v_start ≠ 0) the first tangent is the start velocity's direction, scaled
// so that its largest coordinate moves at full speed: the path leaves the first waypoint the way
// the robot is moving (a Hermite segment that bulges toward the next waypoint), so the profile
// can start at exactly v_start instead of a velocity the first segment cannot reconcile with
// it. *start_speed receives ṡ at the start (0 at rest).
Path MakePath(const std::vector<VectorXd>& q, const VectorXd& vmax, const VectorXd& v_start,
              double* start_speed) {
  const int N = static_cast<int>(q.size());
  Path p;
  p.du.resize(N - 1);
  for (int i = 0; i + 1 < N; ++i) {
    p.du[i] = ((q[i + 1] - q[i]).cwiseAbs().cwiseQuotient(vmax)).maxCoeff();
  }
  p.d.assign(N, VectorXd::Zero(q[0].size()));
  for (int i = 0; i < N; ++i) {
    const bool has_left = i > 0 && p.du[i - 1] > 0, has_right = i + 1 < N && p.du[i] > 0;
    if (has_left && has_right) {
      const double a = p.du[i - 1], b = p.du[i];
      p.d[i] = (a * a * (q[i + 1] - q[i]) + b * b * (q[i] - q[i - 1])) / (a * b * (a + b));
    } else if (has_right) {
      p.d[i] = (q[i + 1] - q[i]) / p.du[i];
    } else if (has_left) {
      p.d[i] = (q[i] - q[i - 1]) / p.du[i - 1];
    }
  }
  *start_speed = 0;
  const double s0 = v_start.cwiseAbs().cwiseQuotient(vmax).maxCoeff();
  if (s0 > 1e-9 && p.du[0] > 0) {
    p.d[0] = v_start / s0;
    *start_speed = s0;
  }
  // Second derivatives of the Hermite segments at their ends (a cubic's is linear: these are its
  // extremes over the segment).
  p.dd.assign(N, VectorXd::Zero(q[0].size()));
  p.dd2 = p.dd;
  for (int i = 0; i + 1 < N; ++i) {
    const double h = p.du[i];
    if (h <= 0) continue;
    const VectorXd delta = q[i + 1] - q[i];
    p.dd2[i] = (6 * delta - 4 * h * p.d[i] - 2 * h * p.d[i + 1]) / (h * h);
    p.dd[i + 1] = (-6 * delta + 2 * h * p.d[i] + 4 * h * p.d[i + 1]) / (h * h);
  }
  for (int i = 0; i < N; ++i) {  // where only one side exists, it stands for both
    if (i == 0) p.dd[i] = p.dd2[i];
    if (i == N - 1) p.dd2[i] = p.dd[i];
  }
  return p;
}

// TOPP-RA on a grid: at each point the tangent d and second derivative c, the step du to the next.
// Returns x = ṡ² per point.
struct Grid {
  std::vector<VectorXd> d, c, c2;  // tangent and the two one-sided second derivatives
  std::vector<double> du;
};

// The joint acceleration limits of each grid point as bounds on the path acceleration s̈, linear
// in x = ṡ²: a coordinate j with a nonzero tangent d_j bounds s̈ to [−α + β x, α + β x] with
// α = amax_j/|d_j|, β = −c_j/d_j (one pair of lines for each one-sided second derivative c_j);
// a coordinate with a zero tangent bounds x itself: |c_j| x ≤ amax_j.
struct Constraints {
  Constraints(const Grid& g, const VectorXd& amax) {
    const int N = static_cast<int>(g.d.size());
    begin.reserve(N + 1);
    x_limit.assign(N, std::numeric_limits<double>::infinity());
    for (int i = 0; i < N; ++i) {
      begin.push_back(static_cast<int>(alpha.size()));
      const VectorXd &d = g.d[i], &c = g.c[i], &c2 = g.c2[i];
      for (int j = 0; j < d.size(); ++j) {
        for (const double cj : {c[j], c2[j]}) {
          if (std::abs(d[j]) < 1e-12) {
            if (cj != 0) x_limit[i] = std::min(x_limit[i], amax[j] / std::abs(cj));
            continue;
          }
          alpha.push_back(amax[j] / std::abs(d[j]));
          beta.push_back(-cj / d[j]);
        }
      }
    }
    begin.push_back(static_cast<int>(alpha.size()));
  }
  std::vector<int> begin;  // per point, its first line; begin[i + 1] ends it
  std::vector<double> alpha, beta;
  std::vector<double> x_limit;  // per point
};

// The acceleration interval [lo, hi] of s̈ at grid point i and speed² x (lo > hi: infeasible).
void AccelerationInterval(const Constraints& k, int i, double x, double* lo, double* hi) {
  *lo = -std::numeric_limits<double>::infinity();
  *hi = std::numeric_limits<double>::infinity();
  if (x > k.x_limit[i]) {
    *lo = 1;
    *hi = 0;
    return;
  }
  for (int m = k.begin[i]; m < k.begin[i + 1]; ++m) {
    const double bx = k.beta[m] * x;
    *lo = std::max(*lo, bx - k.alpha[m]);
    *hi = std::min(*hi, bx + k.alpha[m]);
  }
}

double VelocityCap(const VectorXd& d, const VectorXd& c, const VectorXd& c2, const VectorXd& vmax,
                   const VectorXd& amax) {
  double cap = std::numeric_limits<double>::infinity();
  for (int j = 0; j < d.size(); ++j) {
    if (std::abs(d[j]) > 1e-12) cap = std::min(cap, std::pow(vmax[j] / d[j], 2));
    const double cj = std::max(std::abs(c[j]), std::abs(c2[j]));
    if (std::abs(d[j]) < 1e-12 && cj > 1e-12) cap = std::min(cap, amax[j] / cj);
  }
  return std::isfinite(cap) ? cap : 1e12;
}

// The largest speed² x ≤ cap at a grid point from which some admissible path acceleration a
// reaches speed² ≤ next over a step of length h without stopping below 0:
//   max x  s.t.  L(x) ≤ U(x),  L = max(−x/2h, lower joint bounds),  U = min((next − x)/2h, upper),
// each bound linear in x. U − L is concave and piecewise linear, so Newton's method from the
// right (x = cap) walks down its pieces to the root in a few steps, each one pass over the
// joints; its tangent lies above it, so every iterate stays at or right of the root.
double LargestControllable(const Constraints& k, int i, double h, double next, double cap) {
  // f(x) = U(x) − L(x) and its slope on the active pieces.
  const double inv_2h = 1 / (2 * h);
  auto evaluate = [&](double x, double* slope) {
    if (x > k.x_limit[i]) return -std::numeric_limits<double>::infinity();
    double L = -x * inv_2h, Ls = -inv_2h;
    double U = (next - x) * inv_2h, Us = -inv_2h;
    for (int m = k.begin[i]; m < k.begin[i + 1]; ++m) {
      const double bx = k.beta[m] * x;
      const double lo = bx - k.alpha[m], hi = bx + k.alpha[m];
      if (lo > L) L = lo, Ls = k.beta[m];
      if (hi < U) U = hi, Us = k.beta[m];
    }
    *slope = Us - Ls;
    return U - L;
  };
  double slope = 0;
  double x = cap;
  double f = evaluate(x, &slope);
  if (f >= 0) return cap;
  for (int it = 0; it < 50; ++it) {
    if (!std::isfinite(f) || !(slope < 0)) break;  // no root to the left along this piece
    const double x_next = x - f / slope;
    if (!(x_next < x)) break;
    x = std::max(0.0, x_next);
    f = evaluate(x, &slope);
    if (f >= -1e-12 * (1 + std::abs(x))) return std::max(0.0, x * (1 - 1e-12));
    if (x == 0.0) break;
  }
  // Fallback (a zero-joint piece or a degenerate corner): bisection on [0, x].
  double a = 0, b = x;
  if (evaluate(0.0, &slope) < 0) return 0.0;
  for (int it = 0; it < 60 && b - a > 1e-14 * std::max(1.0, b); ++it) {
    const double m = 0.5 * (a + b);
    (evaluate(m, &slope) >= 0 ? a : b) = m;
  }
  return a;
}

// TOPP-RA's two passes over a grid under per-point speed² caps. The passes' results are kept, so
// that after a few caps are lowered only the part of each pass that the change reaches is run
// again (same inputs, same arithmetic: the result equals a full run bit for bit).
class Toppra {
 public:
  Toppra(const Grid& g, const VectorXd& amax, double x0, std::vector<double> cap)
      : g_(g), constraints_(g, amax), x0_(x0), cap_(std::move(cap)) {
    const int N = static_cast<int>(g_.d.size());
    reach_.assign(N, std::numeric_limits<double>::quiet_NaN());
    x_.assign(N, std::numeric_limits<double>::quiet_NaN());
    reach_[N - 1] = 0;
    Run(0, N - 1);
  }

  // Lowers cap[i] to `value` (the caller then calls Update with the range it changed).
  void LowerCap(int i, double value) { cap_[i] = std::min(cap_[i], value); }
  const std::vector<double>& cap() const { return cap_; }
  const Constraints& constraints() const { return constraints_; }
  // Speed² per grid point.
  const std::vector<double>& x() const { return x_; }

  // Re-runs the passes after caps in [lo, hi] changed.
  void Run(int lo, int hi) {
    const int N = static_cast<int>(g_.d.size());
    // Backward: the largest speed² at i from which the end can still be reached at rest. Below
    // `lo` an unchanged value means everything below is unchanged too.
    int r_lo = N, r_hi = -1;
    for (int i = std::min(hi, N - 2); i >= 0; --i) {
      const double h = g_.du[i];
      const double r =
          h <= 0 ? 0.0 : LargestControllable(constraints_, i, h, reach_[i + 1], cap_[i]);
      if (!(r == reach_[i])) {
        reach_[i] = r;
        r_lo = i;
        r_hi = std::max(r_hi, i);
      } else if (i < lo) {
        break;
      }
    }
    if (r_hi < 0) return;
    // Forward: as fast as the controllable set allows, from the first changed point on; past the
    // last changed one an unchanged value ends it.
    if (r_lo == 0) x_[0] = std::clamp(x0_, 0.0, reach_[0]);
    for (int i = std::max(0, r_lo - 1); i + 1 < N; ++i) {
      const double h = g_.du[i];
      double next = 0;
      if (h > 0) {
        double a_lo, a_hi;
        AccelerationInterval(constraints_, i, x_[i], &a_lo, &a_hi);
        double a = std::min(a_hi, (reach_[i + 1] - x_[i]) / (2 * h));
        if (!(a >= a_lo)) a = std::max(a_lo, (0.0 - x_[i]) / (2 * h));  // numerical corner
        next = std::clamp(x_[i] + 2 * h * a, 0.0, reach_[i + 1]);
      }
      if (next == x_[i + 1] && i + 1 > r_hi) break;
      x_[i + 1] = next;
    }
  }

 private:
  const Grid& g_;
  const Constraints constraints_;
  double x0_;
  std::vector<double> cap_, reach_, x_;
};

// Speed² caps per grid point from the velocity limits (and the acceleration limits where the
// tangent vanishes).
std::vector<double> VelocityCaps(const Grid& g, const VectorXd& vmax, const VectorXd& amax) {
  std::vector<double> cap(g.d.size());
  for (std::size_t i = 0; i < cap.size(); ++i)
    cap[i] = VelocityCap(g.d[i], g.c[i], g.c2[i], vmax, amax);
  return cap;
}

// Time over a grid step of length du from speed² x0 to x1: constant path acceleration, or, when
// that is slower (both speeds near zero), accelerating at `a_lim` up to at most the speed² cap
// and decelerating again.
double SegmentTime(double du, double x0, double x1, double a_lim, double cap) {
  if (du <= 0) return kPause;
  const double r0 = std::sqrt(x0), r1 = std::sqrt(x1);
  const double constant =
      r0 + r1 > 0 ? 2 * du / (r0 + r1) : std::numeric_limits<double>::infinity();
  const double a = std::isfinite(a_lim) ? std::max(a_lim, 1e-12) : 1e12;
  const double c = std::isfinite(cap) ? cap : 1e12;
  const double peak2 = std::min(0.5 * (x0 + x1) + a * du, std::max({c, x0, x1}));
  const double peak = std::sqrt(peak2);
  const double ramps = (peak2 - x0) / (2 * a) + (peak2 - x1) / (2 * a);  // path length of ramps
  const double cruise = peak > 0 ? std::max(0.0, du - ramps) / peak : 0.0;
  const double ramped = (2 * peak - r0 - r1) / a + cruise;
  // The profile's constant acceleration is kept unless it is clearly not what a stop-and-go step
  // needs (both speeds near zero).
  return ramped < 0.5 * constant ? ramped : constant;
}

// Hermite segment extremes for one coordinate over a segment of duration 1/inv_h: the largest
// |velocity| (at the ends or the interior extremum) and |acceleration| (at the ends: a cubic's
// acceleration is linear).
void SegmentExtremes(double q0, double q1, double v0, double v1, double inv_h, double* vpeak,
                     double* apeak) {
  const double delta = (q1 - q0) * inv_h;  // mean velocity
  const double a0 = (6 * delta - 4 * v0 - 2 * v1) * inv_h;
  const double a1 = (-6 * delta + 2 * v0 + 4 * v1) * inv_h;
  *apeak = std::max(std::abs(a0), std::abs(a1));
  // v(τ) = v0 + B τ + A τ², τ ∈ [0, 1].
  const double A = -6 * delta + 3 * (v0 + v1), B = 6 * delta - 4 * v0 - 2 * v1;
  double v = std::max(std::abs(v0), std::abs(v1));
  if (std::abs(A) > 1e-300) {
    const double tau = -B / (2 * A);
    if (tau > 0 && tau < 1) v = std::max(v, std::abs(v0 + B * tau + A * tau * tau));
  }
  *vpeak = v;
}

// How far a Hermite segment of duration h passes beyond the interval between its end positions
// (0 when it stays between them): where v(τ) = v0 + B τ + A τ² vanishes inside the segment,
// q(τ) = q0 + h (v0 τ + B τ²/2 + A τ³/3).
double SegmentExcursion(double q0, double q1, double v0, double v1, double h) {
  const double delta = (q1 - q0) / h;
  const double A = -6 * delta + 3 * (v0 + v1), B = 6 * delta - 4 * v0 - 2 * v1;
  const double lo = std::min(q0, q1), hi = std::max(q0, q1);
  double excursion = 0;
  auto at = [&](double tau) {
    if (!(tau > 0 && tau < 1)) return;
    const double q = q0 + h * tau * (v0 + tau * (B / 2 + tau * A / 3));
    excursion = std::max({excursion, q - hi, lo - q});
  };
  if (std::abs(A) > 1e-300) {
    const double disc = B * B - 4 * A * v0;
    if (disc >= 0) {
      const double r = std::sqrt(disc);
      at((-B + r) / (2 * A));
      at((-B - r) / (2 * A));
    }
  } else if (std::abs(B) > 1e-300) {
    at(-v0 / B);
  }
  return excursion;
}

}  // namespace

RetimeResult Retime(const std::vector<VectorXd>& q, const VectorXd& vmax, const VectorXd& amax,
                    const VectorXd& v_start, double start_allowance) {
  CheckInput(q, vmax, amax, v_start);
  SAKI_THROW_UNLESS(std::isfinite(start_allowance) && start_allowance >= 1,
                    "retime: start_allowance " + std::to_string(start_allowance) +
                        " must be finite and at least 1");
  const int N = static_cast<int>(q.size()), D = static_cast<int>(vmax.size());
  double start_speed = 0;
  const Path path = MakePath(q, vmax, v_start, &start_speed);
  const Grid grid{path.d, path.dd, path.dd2, path.du};
  // The profile is planned a hair inside the limits so that a plan exactly consistent with it
  // passes the exact check.
  const VectorXd vplan = vmax * (1 - 1e-6), aplan = amax * (1 - 1e-6);
  const double x0 = start_speed * start_speed;  // the profile starts at v_start
  Toppra toppra(grid, aplan, x0, VelocityCaps(grid, vplan, aplan));
  // Per segment: the acceleration a ramp may use and the speed² cap of its two ends (fixed by
  // the path; the repair's caps only lower the profile).
  std::vector<double> ramp_acceleration(N - 1), ramp_cap(N - 1);
  for (int i = 0; i + 1 < N; ++i) {
    double lo;
    AccelerationInterval(toppra.constraints(), i, 0.0, &lo, &ramp_acceleration[i]);
    ramp_cap[i] = std::min(toppra.cap()[i], toppra.cap()[i + 1]);
  }
  RetimeResult out;
  std::vector<double> h(N - 1);
  out.velocity.assign(N, VectorXd::Zero(D));
  auto build = [&](const std::vector<double>& x) {
    for (int i = 0; i < N; ++i) out.velocity[i] = std::sqrt(x[i]) * path.d[i];
    out.velocity[0] = v_start;
    out.velocity[N - 1].setZero();
    for (int i = 0; i + 1 < N; ++i) {
      h[i] = SegmentTime(path.du[i], x[i], x[i + 1], ramp_acceleration[i], ramp_cap[i]);
      if (path.du[i] <= 0) {  // a pause: at rest at both ends (the start keeps its velocity)
        if (i > 0) out.velocity[i].setZero();
        out.velocity[i + 1].setZero();
      }
    }
  };
  // Largest limit ratio of segment i (1 = at a limit); acceleration ratios as square roots, the
  // factor by which time would have to stretch.
  const double safety = 1.0 - 1e-10;
  VectorXd inv_v(D), inv_a(D), inv_a_start(D);
  for (int j = 0; j < D; ++j) {
    inv_v[j] = 1.0 / (vmax[j] * safety);
    inv_a[j] = 1.0 / (amax[j] * safety);
    inv_a_start[j] = inv_a[j] / start_allowance;
  }
  auto segment_ratio = [&](int i) {
    const VectorXd& inv_acc = i == 0 ? inv_a_start : inv_a;
    const double inv_h = 1.0 / h[i];
    const VectorXd &q0 = q[i], &q1 = q[i + 1], &v0 = out.velocity[i], &v1 = out.velocity[i + 1];
    double v_ratio = 0, a_ratio = 0;
    for (int j = 0; j < D; ++j) {
      double vp, ap;
      SegmentExtremes(q0[j], q1[j], v0[j], v1[j], inv_h, &vp, &ap);
      v_ratio = std::max(v_ratio, vp * inv_v[j]);
      a_ratio = std::max(a_ratio, ap * inv_acc[j]);
    }
    return std::max(v_ratio, std::sqrt(a_ratio));
  };
  // 1. Profile; where a Hermite segment still exceeds a limit (the path's curvature between
  //    knots), cap the speed at its knots and plan again.
  //    Where lowering the speed does not help (a segment nearly at rest, whose Hermite curve
  //    deviates from the path's direction), stretch the segment's time instead.
  std::vector<double> stretch(N - 1, 1.0), previous(N - 1, std::numeric_limits<double>::infinity());
  for (int round = 0;; ++round) {
    const std::vector<double>& x = toppra.x();
    build(x);
    for (int i = 0; i + 1 < N; ++i) h[i] *= stretch[i];
    int lo = N, hi = -1;
    for (int i = 1; i + 1 < N; ++i) {
      const double ratio = segment_ratio(i);
      if (ratio <= 1.0) {
        previous[i] = std::numeric_limits<double>::infinity();
        continue;
      }
      if (ratio > 0.95 * previous[i]) stretch[i] *= ratio * 1.01;
      const double f = ratio * ratio * 1.01;  // speed² scales the curvature part
      for (int k : {i, i + 1}) toppra.LowerCap(k, x[k] / f);
      lo = std::min(lo, i);
      hi = std::max(hi, i + 1);
      previous[i] = ratio;
    }
    if (hi < 0 || round == 30) break;
    toppra.Run(lo, hi);
    ++out.repair_passes;
  }
  // 2. The first segment starts at the given velocity: stretch it until it is within limits.
  for (int it = 0; it < 200 && segment_ratio(0) > 1.0; ++it) {
    h[0] *= 1.05;
    ++out.repair_passes;
  }
  // 3. Whatever still exceeds: slow down everything but the start velocity, uniformly.
  for (int it = 0; it < 200; ++it) {
    double worst = 0;
    for (int i = 0; i + 1 < N; ++i) worst = std::max(worst, segment_ratio(i));
    if (worst <= 1.0) break;
    const double f = worst * 1.001;
    for (int i = 0; i + 1 < N; ++i) h[i] *= f;
    for (int i = 1; i + 1 < N; ++i) out.velocity[i] /= f;
    ++out.repair_passes;
    if (it == 199) throw Error("retime: could not bring the plan within its limits");
  }
  out.t.assign(N, 0.0);
  for (int i = 0; i + 1 < N; ++i) out.t[i + 1] = out.t[i] + h[i];
  for (int j = 0; j < D; ++j) {
    const double e =
        SegmentExcursion(q[0][j], q[1][j], out.velocity[0][j], out.velocity[1][j], h[0]);
    if (e > out.start_excursion) {
      out.start_excursion = e;
      out.start_excursion_coordinate = j;
    }
  }
  return out;
}

double TimeOptimalDuration(const std::vector<VectorXd>& q, const VectorXd& vmax,
                           const VectorXd& amax, const VectorXd& v_start, int subdivisions) {
  CheckInput(q, vmax, amax, v_start);
  SAKI_THROW_UNLESS(subdivisions >= 1, "TimeOptimalDuration: subdivisions must be positive");
  double start_speed = 0;
  const Path path = MakePath(q, vmax, v_start, &start_speed);
  const int N = static_cast<int>(q.size());
  Grid grid;
  for (int i = 0; i + 1 < N; ++i) {
    const double h = path.du[i];
    const VectorXd delta = q[i + 1] - q[i];
    for (int s = 0; s < subdivisions; ++s) {
      const double tau = static_cast<double>(s) / subdivisions;
      // Hermite derivatives in u at τ.
      const VectorXd d1 = h > 0 ? VectorXd(((6 * tau * tau - 6 * tau) * (-delta) / h) +
                                           (3 * tau * tau - 4 * tau + 1) * path.d[i] +
                                           (3 * tau * tau - 2 * tau) * path.d[i + 1])
                                : VectorXd(VectorXd::Zero(delta.size()));
      const VectorXd d2 =
          h > 0 ? VectorXd(((12 * tau - 6) * (-delta) / (h * h)) + (6 * tau - 4) * path.d[i] / h +
                           (6 * tau - 2) * path.d[i + 1] / h)
                : VectorXd(VectorXd::Zero(delta.size()));
      grid.d.push_back(d1);
      grid.c.push_back(d2);
      grid.c2.push_back(d2);
      grid.du.push_back(h / subdivisions);
    }
  }
  grid.d.push_back(path.d[N - 1]);
  grid.c.push_back(path.dd[N - 1]);
  grid.c2.push_back(path.dd[N - 1]);
  const double x0 = start_speed * start_speed;
  const Toppra toppra(grid, amax, x0, VelocityCaps(grid, vmax, amax));
  const std::vector<double>& x = toppra.x();
  double T = 0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    double lo, hi;
    AccelerationInterval(toppra.constraints(), static_cast<int>(i), 0.0, &lo, &hi);
    const double cap =
        std::min(VelocityCap(grid.d[i], grid.c[i], grid.c2[i], vmax, amax),
                 VelocityCap(grid.d[i + 1], grid.c[i + 1], grid.c2[i + 1], vmax, amax));
    T += grid.du[i] > 0 ? SegmentTime(grid.du[i], x[i], x[i + 1], hi, cap) : 0.0;
  }
  return T;
}

double LimitRatio(const std::vector<VectorXd>& q, const RetimeResult& timing, const VectorXd& vmax,
                  const VectorXd& amax) {
  double worst = 0;
  const int N = static_cast<int>(q.size());
  for (int i = 0; i + 1 < N; ++i) {
    const double h = timing.t[i + 1] - timing.t[i];
    for (int j = 0; j < vmax.size(); ++j) {
      const double q0 = q[i][j], q1 = q[i + 1][j];
      const double v0 = timing.velocity[i][j], v1 = timing.velocity[i + 1][j];
      const double delta = q1 - q0;
      const double a0 = (6 * delta - 4 * v0 * h - 2 * v1 * h) / (h * h);
      const double a1 = (-6 * delta + 2 * v0 * h + 4 * v1 * h) / (h * h);
      const double vmid = 1.5 * delta / h - 0.25 * (v0 + v1);
      const double amid = (v1 - v0) / h;
      worst =
          std::max({worst, std::abs(v0) / vmax[j], std::abs(v1) / vmax[j], std::abs(vmid) / vmax[j],
                    std::abs(a0) / amax[j], std::abs(a1) / amax[j], std::abs(amid) / amax[j]});
    }
  }
  return worst;
}

}  // namespace saki::wholebody

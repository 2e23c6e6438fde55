#pragma once

namespace saki::eval {

/// The Wilson score interval of a binomial proportion: `successes` of `trials` at the normal
/// quantile `z` (1.96: 95 %). Returns [lo, hi] in [0, 1]; [0, 1] for zero trials.
struct Interval {
  double lo = 0, hi = 1;
};
Interval Wilson(int successes, int trials, double z = 1.959963984540054);

/// The q-quantile (0 ≤ q ≤ 1) of sorted values by the nearest-rank rule; 0 for none.
double Quantile(const double* sorted, int count, double q);

}  // namespace saki::eval

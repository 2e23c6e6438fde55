#include "eval/statistics.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace saki::eval {

Interval Wilson(int successes, int trials, double z) {
  SAKI_THROW_UNLESS(trials >= 0 && successes >= 0 && successes <= trials,
                    "Wilson: need 0 <= successes <= trials");
  if (trials == 0) return {0.0, 1.0};
  const double n = trials, p = successes / n, z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double Quantile(const double* sorted, int count, double q) {
  if (count <= 0) return 0;
  const int rank = std::clamp(static_cast<int>(std::ceil(q * count)) - 1, 0, count - 1);
  return sorted[rank];
}

}  // namespace saki::eval

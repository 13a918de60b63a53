module;
#include <cmath>
#include <span>
module mimic.learners.common;
import mimic.core;

namespace mimic::learners {

Interval wilson_interval(int successes, int trials, double z) {
  core::check(trials > 0 && successes >= 0 && successes <= trials,
              "wilson_interval: need 0 <= successes <= trials, trials > 0");
  const double n = trials;
  const double p = successes / n;
  const double z2 = z * z;
  const double centre = (p + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z * std::sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n);
  return {std::fmax(0.0, centre - half), std::fmin(1.0, centre + half)};
}

double mean(std::span<const double> values) {
  if (values.empty()) return 0.0;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double sample_sd(std::span<const double> values) {
  if (values.size() < 2) return 0.0;
  const double m = mean(values);
  double sq = 0.0;
  for (double v : values) sq += (v - m) * (v - m);
  return std::sqrt(sq / static_cast<double>(values.size() - 1));
}

}  // namespace mimic::learners

module;
#include <span>
export module mimic.learners.common:stats;

export namespace mimic::learners {

/// A two-sided confidence interval [low, high].
struct Interval {
  double low = 0.0;
  double high = 0.0;
};

/// Wilson score interval for `successes` out of `trials` at normal quantile `z` (1.96 → 95 %).
Interval wilson_interval(int successes, int trials, double z = 1.959963984540054);

/// Mean of the values (0 for none).
double mean(std::span<const double> values);

/// Sample standard deviation (ddof 1; 0 for fewer than two values).
double sample_sd(std::span<const double> values);

}  // namespace mimic::learners

module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
module mimic.optim;

import mimic.core;

namespace mimic::optim {

double LrSchedule::factor(std::int64_t k) const {
  core::check(k >= 0, "LrSchedule::factor: negative step");
  switch (kind) {
    case ScheduleKind::constant:
      return 1.0;
    case ScheduleKind::warmup_cosine: {
      if (k < warmup_steps)
        return static_cast<double>(k) / static_cast<double>(std::max<std::int64_t>(1, warmup_steps));
      const double progress = static_cast<double>(k - warmup_steps) /
                              static_cast<double>(std::max<std::int64_t>(1, total_steps - warmup_steps));
      return std::max(0.0, 0.5 * (1.0 + std::cos(std::numbers::pi * progress)));
    }
    case ScheduleKind::step:
      return std::pow(gamma, static_cast<double>(k / step_size));
  }
  return 1.0;
}

LrSchedule constant_schedule(double base_lr) {
  LrSchedule s;
  s.base_lr = base_lr;
  return s;
}

LrSchedule warmup_cosine_schedule(double base_lr, std::int64_t warmup_steps, std::int64_t total_steps) {
  core::check(warmup_steps >= 0 && total_steps >= 0, "warmup_cosine_schedule: negative step counts");
  LrSchedule s;
  s.kind = ScheduleKind::warmup_cosine;
  s.base_lr = base_lr;
  s.warmup_steps = warmup_steps;
  s.total_steps = total_steps;
  return s;
}

LrSchedule warmup_cosine_579(double base_lr, std::int64_t total_steps) {
  return warmup_cosine_schedule(base_lr, total_steps / 10, total_steps);
}

LrSchedule step_schedule(double base_lr, std::int64_t step_size, double gamma) {
  core::check(step_size > 0, "step_schedule: step_size must be positive");
  LrSchedule s;
  s.kind = ScheduleKind::step;
  s.base_lr = base_lr;
  s.step_size = step_size;
  s.gamma = gamma;
  return s;
}

}  // namespace mimic::optim

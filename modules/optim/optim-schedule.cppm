module;
#include <cstdint>
export module mimic.optim:schedule;

export namespace mimic::optim {

/// Learning-rate schedule families (docs/algorithms.md §1.4).
enum class ScheduleKind { constant, warmup_cosine, step };

/// A LambdaLR-style schedule: optimiser step k (0-based) uses lr(k) = base_lr · λ(k).
struct LrSchedule {
  ScheduleKind kind = ScheduleKind::constant;
  double base_lr = 1e-3;
  std::int64_t warmup_steps = 0;  // W (warmup_cosine)
  std::int64_t total_steps = 0;   // T (warmup_cosine)
  std::int64_t step_size = 1;     // StepLR period (step)
  double gamma = 0.1;             // StepLR factor (step)

  /// λ(k): constant 1; warmup_cosine k/max(1,W) for k < W, else max(0, ½(1 + cos(π(k−W)/max(1,T−W))));
  /// step gamma^(k / step_size). λ(0) is 0 under warmup.
  [[nodiscard]] double factor(std::int64_t k) const;
  /// base_lr · λ(k).
  [[nodiscard]] double lr(std::int64_t k) const { return base_lr * factor(k); }
};

/// A constant learning rate.
LrSchedule constant_schedule(double base_lr);
/// Linear warmup over W steps then half a cosine to 0 at T (diffusers get_cosine_schedule_with_warmup).
LrSchedule warmup_cosine_schedule(double base_lr, std::int64_t warmup_steps, std::int64_t total_steps);
/// 579 diffusion: T = total steps, W = T // 10.
LrSchedule warmup_cosine_579(double base_lr, std::int64_t total_steps);
/// StepLR: multiply by gamma every step_size steps.
LrSchedule step_schedule(double base_lr, std::int64_t step_size, double gamma);

}  // namespace mimic::optim

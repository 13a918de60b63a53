module;
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>
module mimic.policies;
import mimic.core;

namespace mimic::policies {

core::Expected<void> validate(const DiffusionSpec& s) {
  auto bad = [](const std::string& what) {
    return core::make_error(core::ErrorCode::invalid_argument, "diffusion policy: " + what);
  };
  if (s.obs_dim <= 0 || s.act_dim <= 0) return bad("obs_dim and act_dim must be positive");
  if (s.obs_horizon < 1 || s.action_horizon < 1) return bad("obs_horizon and action_horizon must be >= 1");
  if (s.obs_horizon + s.action_horizon - 1 > s.pred_horizon)
    return bad("obs_horizon + action_horizon - 1 must be <= pred_horizon");
  const int levels = static_cast<int>(s.down_dims.size());
  if (levels >= 1 && s.pred_horizon % (1 << (levels - 1)) != 0)
    return bad("pred_horizon must be divisible by 2^(levels-1) = " + std::to_string(1 << (levels - 1)));
  if (s.num_train_steps < 2) return bad("num_train_steps must be >= 2");
  if (!s.obs_min.empty() &&
      (s.obs_min.size() != static_cast<std::size_t>(s.obs_dim) || s.obs_max.size() != s.obs_min.size()))
    return bad("obs_min/obs_max must have obs_dim entries");
  if (!s.act_min.empty() &&
      (s.act_min.size() != static_cast<std::size_t>(s.act_dim) || s.act_max.size() != s.act_min.size()))
    return bad("act_min/act_max must have act_dim entries");
  return validate(unet_config(s));
}

UnetConfig unet_config(const DiffusionSpec& s) {
  UnetConfig c;
  c.input_dim = s.act_dim;
  c.global_cond_dim = s.obs_horizon * s.obs_dim;
  c.embed_dim = s.embed_dim;
  c.down_dims = s.down_dims;
  c.kernel = s.kernel;
  c.groups = s.groups;
  return c;
}

std::string describe(const DiffusionSpec& s) {
  std::string dims;
  for (std::size_t i = 0; i < s.down_dims.size(); ++i) dims += (i ? "," : "") + std::to_string(s.down_dims[i]);
  return "diffusion unet[" + dims + "] E" + std::to_string(s.embed_dim) + " To" + std::to_string(s.obs_horizon) +
         " Tp" + std::to_string(s.pred_horizon) + " Ta" + std::to_string(s.action_horizon) + " " +
         std::string(beta_schedule_name(s.schedule)) + (s.clip_sample ? " clip" : "") +
         (s.obs_min.empty() ? "" : " minmax");
}

void fit_min_max(std::span<const float> rows, int dim, std::vector<float>& lo, std::vector<float>& hi) {
  core::check(dim > 0 && rows.size() % static_cast<std::size_t>(dim) == 0 && !rows.empty(), "fit_min_max: bad rows");
  lo.assign(rows.begin(), rows.begin() + dim);  // the first row
  hi = lo;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto j = i % static_cast<std::size_t>(dim);
    lo[j] = std::min(lo[j], rows[i]);
    hi[j] = std::max(hi[j], rows[i]);
  }
  for (auto& h : hi) h += 1e-6f;  // 579 get_data_stats: max + 1e-6 guards constant dimensions
}

namespace {

void minmax_forward(std::span<float> rows, const std::vector<float>& lo, const std::vector<float>& hi) {
  if (lo.empty()) return;
  const std::size_t d = lo.size();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t j = i % d;
    rows[i] = 2.0f * ((rows[i] - lo[j]) / (hi[j] - lo[j])) - 1.0f;
  }
}

void minmax_inverse(std::span<float> rows, const std::vector<float>& lo, const std::vector<float>& hi) {
  if (lo.empty()) return;
  const std::size_t d = lo.size();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::size_t j = i % d;
    rows[i] = (rows[i] + 1.0f) / 2.0f * (hi[j] - lo[j]) + lo[j];
  }
}

}  // namespace

ObsQueue::ObsQueue(int n_envs, int obs_dim, int horizon)
    : obs_dim_(obs_dim),
      horizon_(horizon),
      data_(static_cast<std::size_t>(n_envs) * horizon * obs_dim, 0.0f),
      len_(static_cast<std::size_t>(n_envs), 0) {}

void ObsQueue::add(int i, std::span<const float> obs) {
  core::check(i >= 0 && static_cast<std::size_t>(i) < len_.size() && obs.size() == static_cast<std::size_t>(obs_dim_),
              "ObsQueue::add: bad env index or observation size");
  const std::size_t row = static_cast<std::size_t>(horizon_) * obs_dim_;
  float* q = data_.data() + i * row;
  int& len = len_[static_cast<std::size_t>(i)];
  if (len == 0) {
    for (int s = 0; s < horizon_; ++s) std::memcpy(q + s * obs_dim_, obs.data(), obs.size() * sizeof(float));
    len = horizon_;
  } else {
    std::memmove(q, q + obs_dim_, (row - obs_dim_) * sizeof(float));
    std::memcpy(q + row - obs_dim_, obs.data(), obs.size() * sizeof(float));
  }
}

std::span<const float> ObsQueue::stack(int i) const {
  core::check(i >= 0 && static_cast<std::size_t>(i) < len_.size() && len_[static_cast<std::size_t>(i)] > 0,
              "ObsQueue::stack: env index out of range or empty queue");
  const std::size_t row = static_cast<std::size_t>(horizon_) * obs_dim_;
  return {data_.data() + i * row, row};
}

void DiffusionPolicy::normalize_obs(std::span<float> rows) const { minmax_forward(rows, spec_.obs_min, spec_.obs_max); }
void DiffusionPolicy::normalize_actions(std::span<float> rows) const {
  minmax_forward(rows, spec_.act_min, spec_.act_max);
}
void DiffusionPolicy::unnormalize_actions(std::span<float> rows) const {
  minmax_inverse(rows, spec_.act_min, spec_.act_max);
}

DiffusionPolicy::DiffusionPolicy(const DiffusionSpec& spec)
    : spec_(spec), net_(unet_config(spec)), infer_(net_.layout()) {
  if (auto ok = validate(spec); !ok) core::check(false, ok.error().message);
  schedule_ = make_schedule(spec.schedule, spec.num_train_steps, spec.clip_sample);
  set_sampler(SamplerKind::ddpm);
  tbuf_.assign(1, 0);
}

void DiffusionPolicy::set_sampler(SamplerKind kind, int steps) {
  core::check(kind == SamplerKind::ddpm || (steps >= 1 && steps <= spec_.num_train_steps),
              "DiffusionPolicy::set_sampler: DDIM steps must be in [1, num_train_steps]");
  plan_ = make_plan(schedule_, kind, spec_.variant, steps);
}

void DiffusionPolicy::reserve(int n) {
  if (n <= cap_) return;
  const std::size_t m = static_cast<std::size_t>(n) * spec_.pred_horizon * spec_.act_dim;
  x_.resize(m);
  eps_.resize(m);
  z_.resize(m);
  cap_ = n;
}

void DiffusionPolicy::sample_chunks(std::span<const float> cond, int n, std::span<float> out,
                                    std::span<core::Rng> rngs) {
  const std::size_t per = static_cast<std::size_t>(spec_.pred_horizon) * spec_.act_dim;
  const std::size_t cd = static_cast<std::size_t>(spec_.obs_horizon) * spec_.obs_dim;
  core::check(n > 0 && cond.size() >= n * cd && out.size() >= n * per && rngs.size() >= static_cast<std::size_t>(n),
              "DiffusionPolicy::sample_chunks: buffer sizes do not match n");
  reserve(n);
  if (dirty_) {
    infer_.prepare(net_.params().values().data(), bf16_);
    dirty_ = false;
  }
  infer_.reserve(n, spec_.pred_horizon);
  const std::size_t total = n * per;
  for (int i = 0; i < n; ++i) rngs[i].fill_normal(std::span(x_).subspan(i * per, per));
  const int steps = static_cast<int>(plan_.timesteps.size());
  for (int k = 0; k < steps; ++k) {
    tbuf_[0] = plan_.timesteps[static_cast<std::size_t>(k)];
    infer_.forward(x_.data(), tbuf_, cond.data(), n, eps_.data());
    const bool noisy = plan_.coefs[static_cast<std::size_t>(k)].sigma > 0.0f;
    if (noisy)
      for (int i = 0; i < n; ++i) rngs[i].fill_normal(std::span(z_).subspan(i * per, per));
    plan_step(plan_, k, std::span<const float>(eps_.data(), total), std::span(x_.data(), total),
              std::span<const float>(z_.data(), noisy ? total : 0));
  }
  std::memcpy(out.data(), x_.data(), total * sizeof(float));
}

void DiffusionPolicy::reset(int n_envs) {
  n_envs_ = n_envs;
  const std::size_t n = static_cast<std::size_t>(n_envs);
  queue_ = ObsQueue(n_envs, spec_.obs_dim, spec_.obs_horizon);
  chunk_.assign(n * spec_.action_horizon * spec_.act_dim, 0.0f);
  chunk_pos_.assign(n, spec_.action_horizon);
  plan_rows_.assign(n, 0);
  cond_.assign(n * spec_.obs_horizon * spec_.obs_dim, 0.0f);
  chunks_out_.assign(n * spec_.pred_horizon * spec_.act_dim, 0.0f);
  plan_rngs_.assign(n, core::Rng());
  reserve(n_envs);
}

void DiffusionPolicy::reset_env(int i) {
  core::check(i >= 0 && i < n_envs_, "DiffusionPolicy::reset_env: env index out of range");
  queue_.clear(i);
  chunk_pos_[static_cast<std::size_t>(i)] = spec_.action_horizon;
}

void DiffusionPolicy::act(std::span<const double> obs, int n, std::span<double> actions, std::span<core::Rng> rngs,
                          std::span<const std::uint8_t> active) {
  if (n != n_envs_) reset(n);
  const int d = spec_.obs_dim, to = spec_.obs_horizon, a = spec_.act_dim, ta = spec_.action_horizon;
  const std::size_t qrow = static_cast<std::size_t>(to) * d;
  core::check(obs.size() >= static_cast<std::size_t>(n) * d && actions.size() >= static_cast<std::size_t>(n) * a &&
                  rngs.size() >= static_cast<std::size_t>(n),
              "DiffusionPolicy::act: obs (n x obs_dim), actions (n x act_dim) and n rngs expected");
  int n_plan = 0;
  float o[256];
  core::check(d <= 256, "DiffusionPolicy::act: obs_dim > 256");
  auto on = [&](int i) { return active.empty() || active[static_cast<std::size_t>(i)] != 0; };
  for (int i = 0; i < n; ++i) {
    if (!on(i)) continue;
    // 579 add_obs: append, and while the deque is short append the same observation again.
    for (int k = 0; k < d; ++k) o[k] = static_cast<float>(obs[static_cast<std::size_t>(i) * d + k]);
    normalize_obs(std::span(o, static_cast<std::size_t>(d)));
    queue_.add(i, std::span<const float>(o, static_cast<std::size_t>(d)));
    if (chunk_pos_[static_cast<std::size_t>(i)] >= ta) {
      plan_rows_[static_cast<std::size_t>(n_plan)] = i;
      std::memcpy(cond_.data() + n_plan * qrow, queue_.stack(i).data(), qrow * sizeof(float));
      plan_rngs_[static_cast<std::size_t>(n_plan)] = rngs[i];
      ++n_plan;
    }
  }
  if (n_plan > 0) {
    sample_chunks(std::span<const float>(cond_.data(), n_plan * qrow), n_plan, chunks_out_,
                  std::span(plan_rngs_.data(), static_cast<std::size_t>(n_plan)));
    chunks_sampled_ += n_plan;
    network_calls_ += static_cast<std::int64_t>(plan_.timesteps.size());
    const std::size_t per = static_cast<std::size_t>(spec_.pred_horizon) * a;
    for (int r = 0; r < n_plan; ++r) {
      const int i = plan_rows_[static_cast<std::size_t>(r)];
      rngs[i] = plan_rngs_[static_cast<std::size_t>(r)];
      // Executed actions are x[T_o − 1 : T_o − 1 + T_a] of the predicted chunk.
      float* src = chunks_out_.data() + r * per + static_cast<std::size_t>(to - 1) * a;
      unnormalize_actions(std::span(src, static_cast<std::size_t>(ta) * a));
      std::memcpy(chunk_.data() + static_cast<std::size_t>(i) * ta * a, src,
                  static_cast<std::size_t>(ta) * a * sizeof(float));
      chunk_pos_[static_cast<std::size_t>(i)] = 0;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!on(i)) {
      for (int k = 0; k < a; ++k) actions[static_cast<std::size_t>(i) * a + k] = 0.0;
      continue;
    }
    int& pos = chunk_pos_[static_cast<std::size_t>(i)];
    const float* c = chunk_.data() + (static_cast<std::size_t>(i) * ta + pos) * a;
    for (int k = 0; k < a; ++k) actions[static_cast<std::size_t>(i) * a + k] = c[k];
    ++pos;
  }
}

}  // namespace mimic::policies

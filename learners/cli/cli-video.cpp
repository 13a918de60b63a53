module;
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>
module mimic.learners.cli;
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.envs.render;
import mimic.policies;
#ifdef MIMIC_CLI_HAVE_TRAINING
import mimic.learners.common;
#endif

namespace mimic::learners::cli {

namespace render = mimic::envs::render;

namespace {

// One filmed episode on its way to disk: its own renderer (PointMaze draws the path so far), sink
// and temporary file.
struct Film {
  std::optional<render::Renderer> renderer;
  std::optional<render::FrameSink> sink;
  std::optional<AtomicOutput> target;
  VideoEpisode episode;
  bool open = false;
};

core::Expected<void> frame(Film& film, const envs::EnvData& data, int k) {
  render::Overlay overlay{.episode = k,
                          .step = film.episode.length,
                          .episode_return = film.episode.episode_return,
                          .success = data.success[static_cast<std::size_t>(k)] != 0};
  if (auto w = film.sink->write(film.renderer->draw(data, k, overlay)); !w)
    return w.error().with_context(film.episode.path);
  ++film.episode.frames;
  return {};
}

core::Expected<void> close(Film& film) {
  film.open = false;
  if (auto done = film.sink->finish(); !done) return done.error().with_context(film.episode.path);
  return film.target->commit();
}

}  // namespace

core::Expected<void> check_video_support(const envs::registry::EnvInfo& info, const envs::EnvSpec& spec) {
  if (!render::have_ffmpeg())
    return core::make_error(core::ErrorCode::unsupported, "--video needs the ffmpeg binary on PATH");
  if (auto r = render::Renderer::create(info, spec, 64, 64); !r) return r.error().with_context("--video");
  return {};
}

core::Expected<std::vector<VideoEpisode>> record_eval_videos(const envs::Env& env, const envs::registry::EnvInfo& info,
                                                             policies::Policy& policy, const VideoOptions& o) {
  const auto& spec = env.spec();
  const int n = o.episodes;
  const int filmed = std::min(o.record, n);
  core::check(n > 0 && filmed >= 0 && o.episode_length > 0,
              "record_eval_videos: need episodes > 0 and episode_length > 0");
  if (filmed == 0) return std::vector<VideoEpisode>{};
  if (auto ok = check_video_support(info, spec); !ok) return ok.error();
  const int fps = o.fps > 0 ? o.fps : spec.render_fps > 0 ? spec.render_fps : 30;
  std::vector<Film> films(static_cast<std::size_t>(filmed));
  for (int k = 0; k < filmed; ++k) {
    Film& f = films[static_cast<std::size_t>(k)];
    char name[32];
    std::snprintf(name, sizeof name, "eval_%03d.mp4", k);
    f.episode.path = o.dir + "/" + name;
    auto renderer = render::Renderer::create(info, spec, o.size, o.size);
    if (!renderer) return renderer.error().with_context("--video");
    f.renderer.emplace(std::move(*renderer));
    auto target = AtomicOutput::create(f.episode.path, false);
    if (!target) return target.error();
    f.target.emplace(std::move(*target));
    auto sink = render::FrameSink::open(f.target->temp_path(), render::VideoFormat::mp4, o.size, o.size, fps);
    if (!sink) return sink.error().with_context(f.episode.path);
    f.sink.emplace(std::move(*sink));
    f.open = true;
  }

  // The evaluation's rollout (mimic.learners.common rollout, policy only), which has no per-step
  // hook: the same batch, seeds and order. Row k stays bound to episode k (a stateful policy, the
  // diffusion policy, keeps its observation history and action chunk per row); act_active hands a
  // stateless policy the running rows as one dense batch, exactly as rollout() does.
  const int ad = spec.act_dim;
  envs::EnvData data = env.make_data(n);
  data.auto_reset = false;
  env.reset(data, o.env_seed);
  std::vector<core::Rng> policy_rng;
  for (int k = 0; k < n; ++k) policy_rng.push_back(core::Rng(o.policy_seed).split(static_cast<std::uint64_t>(k)));
  for (int k = 0; k < filmed; ++k) {
    if (auto ok = frame(films[static_cast<std::size_t>(k)], data, k); !ok) return ok.error();
  }
  const auto mode = o.deterministic ? policies::ActMode::deterministic : policies::ActMode::sample;
  std::vector<int> active(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) active[static_cast<std::size_t>(k)] = k;
  policy.begin_episodes(n, active);
  std::vector<std::uint8_t> running(static_cast<std::size_t>(n), 1);  // (n) rows whose episode goes on
  std::vector<int> length(static_cast<std::size_t>(n), 0);
  std::vector<double> step_actions(static_cast<std::size_t>(n) * ad, 0.0);
  for (int t = 0; t < o.episode_length && !active.empty(); ++t) {
    policy.act_active(data.obs, n, step_actions, mode, policy_rng, running);  // finished rows: action 0
    env.step(data, step_actions);
    std::vector<int> still;
    for (int k : active) {
      const auto i = static_cast<std::size_t>(k);
      ++length[i];
      const bool done = data.terminated[i] || data.truncated[i] || length[i] >= o.episode_length;
      if (k < filmed) {
        Film& f = films[i];
        f.episode.length = length[i];
        f.episode.episode_return += data.reward[i];
        f.episode.success = data.success[i] != 0;
        if (auto ok = frame(f, data, k); !ok) return ok.error();
        if (done) {
          if (auto ok = close(f); !ok) return ok.error();
        }
      }
      if (done)
        running[i] = 0;
      else
        still.push_back(k);
    }
    active.swap(still);
  }
  std::vector<VideoEpisode> out;
  for (auto& f : films) {
    if (f.open) {
      if (auto ok = close(f); !ok) return ok.error();
    }
    out.push_back(f.episode);
  }
  return out;
}

core::Expected<void> check_video_env(const std::string& env_name) {
  auto env = envs::registry::make_env(env_name);
  if (!env) return env.error();
  auto info = envs::registry::env_info(env_name);
  if (!info) return info.error();
  if (auto ok = check_video_support(*info, (*env)->spec()); !ok) return ok.error();
  if ((*env)->spec().max_steps <= 0)
    return core::make_error(core::ErrorCode::invalid_argument, "--video: env " + env_name + " has no time limit");
  return {};
}

#ifdef MIMIC_CLI_HAVE_TRAINING
core::Expected<void> film_evaluation(const envs::Env& env, const envs::registry::EnvInfo& info,
                                     policies::Policy& policy, const learners::EvalProtocol& protocol, int record,
                                     const std::string& dir) {
  const VideoOptions vo{.episodes = protocol.episodes,
                        .record = record,
                        .episode_length = protocol.episode_length,
                        .env_seed = protocol.env_seed,
                        .policy_seed = protocol.policy_seed,
                        .deterministic = protocol.deterministic,
                        .size = 480,
                        .fps = 0,
                        .dir = dir};
  auto films = record_eval_videos(env, info, policy, vo);
  if (!films) return films.error();
  for (std::size_t k = 0; k < films->size(); ++k) {
    const auto& v = (*films)[k];
    std::fprintf(stderr, "video: %s (test %zu, success %s, reward %s, %d frames)\n", v.path.c_str(), k,
                 learners::python_bool(v.success).c_str(), learners::python_repr(v.episode_return).c_str(), v.frames);
  }
  return {};
}
#endif

}  // namespace mimic::learners::cli

// The training pipeline behind `mimic train` and `mimic main`: resolve the plan and config, build
// the env (and expert), get demonstrations, train with periodic evaluation and best-checkpoint
// selection, evaluate with the course protocol (filming its first episodes with --video), and write
// runs/NAME/. Handout lines go to stdout, progress (a bar on a terminal) to stderr. Every bad input
// is rejected before anything is written. The config, the run folder's files and the periodic
// evaluation are mimic.learners.cli's partitions :run_config, :run_folder and :monitor.
#include "train_run.h"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>
import mimic.core;
import mimic.checkpoint;
import mimic.data;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.policies;
import mimic.learners.common;
import mimic.learners.bc;
import mimic.learners.dagger;
import mimic.learners.reinforce;
import mimic.learners.resume;
import mimic.learners.cli;
import mimic.optim;

namespace mimic_cli {
namespace {

namespace core = mimic::core;
namespace envs = mimic::envs;
namespace reg = mimic::envs::registry;
namespace pol = mimic::policies;
namespace L = mimic::learners;
namespace cli = mimic::learners::cli;
using core::ErrorCode;
using core::make_error;

// Stream ids derived from the run seed; each consumer gets its own, so adding periodic evaluation
// never changes the training run or the final evaluation.
enum Stream : std::uint64_t {
  kInit = 1,
  kOrder = 2,
  kDemoEnv = 3,
  kDemoExpert = 4,
  kEvalEnv = 5,
  kEvalPolicy = 6,
  kPeriodicEnv = 7,
  kPeriodicPolicy = 8,
  kLoop = 9,
  kBaselineInit = 10,
};
std::uint64_t stream(std::uint64_t seed, Stream s) { return core::mix64(seed, s); }

core::Expected<L::Transitions> load_dataset(const std::string& path, const envs::EnvSpec& env) {
  auto ds = mimic::data::read_dataset(path);
  if (!ds) return ds.error();
  if (auto ok = mimic::data::check_dims(*ds, path, env.obs_dim, env.act_dim); !ok) return ok.error();
  const auto pairs = mimic::data::training_pairs(*ds);
  L::Transitions t;
  t.obs_dim = env.obs_dim;
  t.act_dim = env.act_dim;
  t.obs = pairs.obs;
  t.actions = pairs.actions;
  if (t.size() == 0) return make_error(ErrorCode::invalid_argument, "dataset " + path + ": no transitions");
  return t;
}

int fail(const core::Error& e) { return cli::report(e); }

int run_plan(const L::RunPlan& plan, const TrainFlags& f) {
  auto config_or = cli::build_run_config(plan, {f.configs, f.sets, f.seed, f.expert_episodes});
  if (!config_or) return fail(config_or.error());
  L::Config& c = *config_or;
  if (f.help_config) {
    std::printf("config keys of algo %s (%s %s on %s):\n%s", plan.algo.c_str(), plan.policy.c_str(),
                plan.course.empty() ? "generic defaults" : ("course " + plan.course + " defaults").c_str(),
                plan.env.c_str(), c.describe().c_str());
    return 0;
  }
  auto kind = pol::parse_kind(plan.policy);
  if (!kind) return fail(kind.error());
  reg::EnvOptions env_options;
  env_options.params = f.env_params;
  auto env_or = reg::make_env(plan.env, env_options);
  if (!env_or) return fail(env_or.error());
  const envs::Env& env = **env_or;
  const auto& spec = env.spec();
  const int length = c.integer("episode_length") > 0 ? static_cast<int>(c.integer("episode_length")) : spec.max_steps;
  if (length <= 0)
    return fail(make_error(ErrorCode::invalid_argument, "env " + plan.env + " has no time limit; set episode_length"));
  const std::uint64_t seed = static_cast<std::uint64_t>(c.integer("seed"));
  auto style = cli::parse_progress_style(f.progress, stderr);
  if (!style) return fail(style.error().with_context("--progress"));
  auto info = reg::env_info(plan.env);
  if (!info) return fail(info.error());
  if (f.video > 0) {
    if (auto ok = cli::check_video_support(*info, spec); !ok) return fail(ok.error());
  }
  const bool needs_expert = plan.algo == "dagger" || (plan.algo == "bc" && f.dataset.empty());
  std::unique_ptr<envs::Expert> expert;
  if (needs_expert) {
    reg::ExpertOptions eo;
    eo.mode = c.text("expert_mode");
    auto e = reg::make_expert(plan.env, eo, env_options);
    if (!e) return fail(e.error());
    expert = std::move(*e);
  }
  L::Transitions demos;
  demos.obs_dim = spec.obs_dim;
  demos.act_dim = spec.act_dim;
  if (plan.algo != "reinforce") {
    if (!f.dataset.empty()) {
      auto t = load_dataset(f.dataset, spec);
      if (!t) return fail(t.error());
      demos = std::move(*t);
    } else {
      L::RolloutOptions ro;
      ro.episodes = static_cast<int>(c.integer("expert_episodes"));
      ro.episode_length = length;
      ro.env_seed = stream(seed, kDemoEnv);
      ro.expert_seed = stream(seed, kDemoExpert);
      ro.fresh_labels = c.text("demo_expert_reset") == "state";
      ro.expert_carry_over = c.boolean("expert_carry_over");
      if (ro.episodes <= 0)
        return fail(make_error(ErrorCode::invalid_argument, "expert_episodes must be positive without --dataset"));
      const auto paths = L::rollout(env, nullptr, expert.get(), ro);
      for (const auto& p : paths) demos.append(p);
    }
  }
  if (plan.algo == "bc" && demos.size() < c.integer("batch_size")) {
    return fail(make_error(ErrorCode::invalid_argument, "bc: " + std::to_string(demos.size()) +
                                                            " demonstration samples, fewer than batch_size " +
                                                            std::to_string(c.integer("batch_size"))));
  }
  auto policy_or = pol::make_policy(cli::policy_spec_from_config(c, *kind, spec, &demos));
  if (!policy_or) return fail(policy_or.error());
  pol::Policy& policy = **policy_or;
  core::Rng init_rng(stream(seed, kInit));
  policy.init(init_rng);

  // --resume: the snapshot is read (and checked against this command) before anything is written.
  namespace R = mimic::learners::resume;
  std::optional<R::Snapshot> snap;
  if (!f.resume.empty()) {
    auto s = R::load(f.resume + "/" + R::kFileName);
    if (!s) return fail(s.error().with_context("--resume " + f.resume));
    if (s->progress.command != resumable_command(f.command)) {
      return fail(make_error(ErrorCode::invalid_argument, "--resume " + f.resume +
                                                              ": this run was started with other flags; "
                                                              "pass --resume alone to continue it as it was started"));
    }
    snap = std::move(*s);
  }

  // All input is valid: from here on the run folder exists.
  auto run_or = cli::open_run_folder(!f.resume.empty() ? f.resume
                                     : f.out.empty()   ? "runs/" + plan.run_name
                                                       : f.out,
                                     plan, c, length, seed);
  if (!run_or) return fail(run_or.error());
  cli::RunFolder& run = *run_or;
  if (auto ok = cli::write_run_config(run, plan, policy.spec(), c); !ok) return fail(ok.error());

  const bool course = !plan.course.empty();
  if (course) std::printf("using device cpu\n");
  if (plan.algo != "reinforce" && course) std::printf("Imported Expert data successfully\n");
  if (plan.algo == "dagger" && course) std::printf("Expert policy loaded\n");
  std::fflush(stdout);

  L::EvalProtocol periodic{
      static_cast<int>(c.integer("eval_every_episodes")),
      length,
      c.boolean("eval_deterministic"),
      c.text("eval_success") == "survived" ? L::SuccessRule::survived : L::SuccessRule::final_state,
      stream(seed, kPeriodicEnv),
      stream(seed, kPeriodicPolicy)};
  cli::Monitor mon{env,   policy,          run, periodic, static_cast<int>(c.integer("eval_every")), -1.0,
                   false, policy.params(), -1};
  core::Rng order(stream(seed, kOrder));
  // --resume: snapshots after every unit (epoch, round, iteration) the schedule picks; a restored
  // run continues at snapshot.next with the monitor's and the run folder's state of that moment.
  R::Schedule schedule(f.resume_every, 10.0);
  R::Loop loop;
  loop.policy = &policy;
  loop.order = &order;
  auto restore = [&](int& start) -> core::Expected<void> {
    if (!snap) return {};
    if (auto ok = R::restore(*snap, loop); !ok) return ok.error().with_context("--resume " + f.resume);
    start = snap->progress.next;
    mon.best = snap->progress.best;
    mon.saved_best = snap->progress.saved_best;
    mon.last_good_epoch = snap->progress.last_good_epoch;
    mon.last_good.copy_values_from(policy.params());
    run.metrics = snap->progress.metrics_csv;
    std::fprintf(stderr, "resuming %s after %d of its epochs/rounds/iterations\n", run.dir.c_str(), start);
    return {};
  };
  auto snapshot = [&](int next, int total) -> core::Expected<void> {
    if (!schedule.due(next, total)) return {};
    R::Progress p{next, mon.best, mon.saved_best, mon.last_good_epoch, run.metrics, resumable_command(f.command)};
    return R::save(run.path(R::kFileName), loop, p);
  };
  const auto t0 = std::chrono::steady_clock::now();
  core::Expected<void> trained;
  if (plan.algo == "bc") {
    L::bc::BcOptions o{static_cast<int>(c.integer("num_epochs")), c.integer("num_iters"),
                       static_cast<int>(c.integer("batch_size")), c.real("lr"),
                       static_cast<int>(c.integer("log_every")),  c.real("log_divisor")};
    const int total = o.num_iters > 0 ? 0 : o.num_epochs;
    L::Trainer trainer(policy, mimic::optim::adam(o.lr));
    loop.trainer = &trainer;
    if (auto ok = restore(o.start_epoch); !ok) return fail(ok.error());
    const int units = o.num_iters > 0
                          ? static_cast<int>((o.num_iters + std::max(1, o.log_every) - 1) / std::max(1, o.log_every))
                          : o.num_epochs;
    cli::Progress progress(stderr, *style, total > 0 ? "bc: epoch" : "bc: block", "steps", units);
    progress.set_start(o.start_epoch, trainer.steps());
    std::FILE* out = cli::progress_aware_stdout(progress);
    auto r = L::bc::train_bc(
        policy, demos, o, order, out,
        [&](int epoch, std::int64_t step, double loss) -> core::Expected<void> {
          if (mon.due(epoch)) progress.clear();
          if (auto ok = mon.after(epoch, step, loss, "epoch"); !ok) return ok;
          // The line comes after the snapshot, so a run killed once it appears resumes from this epoch.
          auto saved = snapshot(epoch + 1, units);
          progress.update(epoch + 1, step);
          return saved;
        },
        &trainer);
    cli::close_progress_stdout(out);
    if (!r) trained = r.error();
  } else if (plan.algo == "dagger") {
    L::dagger::DaggerOptions o;
    o.num_dagger_iters = static_cast<int>(c.integer("num_dagger_iters"));
    o.epochs_per_iter = c.integer("epochs_per_iter") >= 0 ? static_cast<int>(c.integer("epochs_per_iter"))
                                                          : static_cast<int>(c.integer("num_epochs") / 10);
    o.num_trajs_per_dagger = static_cast<int>(c.integer("num_trajs_per_dagger"));
    o.batch_size = static_cast<int>(c.integer("batch_size"));
    o.episode_length = length;
    o.lr = c.real("lr");
    o.rollout_deterministic = c.boolean("rollout_deterministic");
    o.beta_schedule = *L::dagger::parse_beta_schedule(c.text("beta_schedule"));
    o.beta_rounds = static_cast<int>(c.integer("beta_rounds"));
    o.beta_p = c.real("beta_p");
    o.beta_per_episode = c.text("beta_granularity") == "episode";
    o.log_every = static_cast<int>(c.integer("log_every"));
    o.fresh_labels = c.text("relabel") == "state";
    o.seed = stream(seed, kLoop);
    L::Trainer trainer(policy, mimic::optim::adam(o.lr));
    loop.trainer = &trainer;
    loop.data = &demos;
    if (auto ok = restore(o.start_round); !ok) return fail(ok.error());
    cli::Progress progress(stderr, *style, "dagger: round", "steps", o.num_dagger_iters);
    progress.set_start(o.start_round, trainer.steps());
    std::FILE* out = cli::progress_aware_stdout(progress);
    const std::int64_t initial = snap ? -1 : demos.size();  // a resumed run has no first round to measure growth from
    auto r = L::dagger::train_dagger(
        policy, demos, env, *expert, o, order, out,
        [&](int round, std::int64_t step, double loss, double) -> core::Expected<void> {
          if (mon.due(round)) progress.clear();
          if (auto ok = mon.after(round, step, loss, "round"); !ok) return ok;
          const double work = initial < 0
                                  ? -1.0
                                  : cli::dagger_work_fraction(step, round + 1, o.num_dagger_iters, o.epochs_per_iter,
                                                              o.batch_size, initial, demos.size());
          auto saved = snapshot(round + 1, o.num_dagger_iters);
          progress.update(round + 1, step, work, std::to_string(demos.size()) + " samples");
          return saved;
        },
        &trainer);
    cli::close_progress_stdout(out);
    if (!r) trained = r.error();
  } else {
    pol::PolicySpec bs = cli::policy_spec_from_config(c, pol::PolicyKind::mlp, spec, nullptr);
    bs.act_dim = 1;
    bs.mse_reduction = pol::MseReduction::mean_all;
    auto baseline = pol::make_policy(bs);
    if (!baseline) return fail(baseline.error());
    core::Rng binit(stream(seed, kBaselineInit));
    (*baseline)->init(binit);
    L::reinforce::ReinforceOptions o;
    o.num_iters = static_cast<int>(c.integer("num_iters"));
    o.num_trajs = static_cast<int>(c.integer("num_trajs"));
    o.episode_length = length;
    o.gamma = c.real("gamma");
    const auto scaling = L::reinforce::parse_return_normalization(c.text("return_normalization"));
    if (!scaling) return fail(scaling.error());
    o.return_normalization = *scaling;
    o.lr = c.real("lr");
    o.baseline_lr = c.real("baseline_lr");
    o.baseline_epochs = static_cast<int>(c.integer("baseline_epochs"));
    o.baseline_batch_size = static_cast<int>(c.integer("baseline_batch_size"));
    o.log_every = static_cast<int>(c.integer("log_every"));
    o.seed = stream(seed, kLoop);
    L::Trainer trainer(policy, mimic::optim::adam(o.lr));
    L::Trainer baseline_trainer(**baseline, mimic::optim::adam(o.baseline_lr));
    loop.trainer = &trainer;
    loop.baseline = baseline->get();
    loop.baseline_trainer = &baseline_trainer;
    if (auto ok = restore(o.start_iter); !ok) return fail(ok.error());
    cli::Progress progress(stderr, *style, "reinforce: iteration", "it", o.num_iters);
    progress.set_start(o.start_iter, o.start_iter);
    std::FILE* out = cli::progress_aware_stdout(progress);
    auto r = L::reinforce::train_reinforce(
        policy, **baseline, env, o, order, out,
        [&](int it, double, int, double loss) -> core::Expected<void> {
          if (mon.due(it)) progress.clear();
          if (auto ok = mon.after(it, it + 1, loss, "iteration"); !ok) return ok;
          auto saved = snapshot(it + 1, o.num_iters);
          progress.update(it + 1, it + 1);
          return saved;
        },
        &trainer, &baseline_trainer);
    cli::close_progress_stdout(out);
    if (!r) trained = r.error();
  }
  std::fflush(stdout);
  if (!trained) {
    std::string where;
    if (mon.last_good_epoch >= 0) {
      policy.params().copy_values_from(mon.last_good);
      if (run.save("last_good.ckpt", policy))
        where = "; the last good weights (after epoch/round " + std::to_string(mon.last_good_epoch) + ") are in " +
                run.path("last_good.ckpt");
    }
    (void)run.flush_metrics();
    return fail(make_error(trained.error().code, "training stopped: " + trained.error().describe() + where));
  }
  const double train_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::fprintf(stderr, "training took %.2f s\n", train_seconds);

  for (const auto& name : {std::string("final.ckpt"),
                           plan.handout_checkpoint.empty() ? std::string() : plan.handout_checkpoint + ".ckpt"}) {
    if (name.empty()) continue;
    if (auto ok = run.save(name, policy); !ok) return fail(ok.error());
  }
  if (!mon.saved_best) {
    if (auto ok = run.save("best.ckpt", policy); !ok) return fail(ok.error());
  }
  L::EvalProtocol final_protocol = periodic;
  final_protocol.episodes = static_cast<int>(c.integer("eval_episodes"));
  final_protocol.env_seed = stream(seed, kEvalEnv);
  final_protocol.policy_seed = stream(seed, kEvalPolicy);
  // Envs with routes (pointmaze-course) report the route split of the successful episodes.
  final_protocol.route_label = info->route_label;
  const auto result = L::evaluate(env, policy, final_protocol);
  if (auto ok = cli::write_final_eval(run, mon.last_good_epoch < 0 ? 0 : -1, result, seed); !ok)
    return fail(ok.error());
  if (f.video > 0) {  // the first episodes of this evaluation, replayed with its seeds
    if (auto ok = cli::film_evaluation(env, *info, policy, final_protocol, f.video, run.path("videos")); !ok)
      return fail(ok.error());
  }
  cli::write_run_plots_or_warn(run);  // loss.png and success.png from the files just written
  cli::print_final_summary(result);
  std::error_code gone;  // the snapshot is stale once the run has finished (--resume then says so)
  std::filesystem::remove(run.path(R::kFileName), gone);
  std::fprintf(stderr, "run folder: %s (total %.2f s)\n", run.dir.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace

int run_train_command(const TrainFlags& f) {
  if (!f.resume.empty() && f.env.empty()) return resume_alone(f);
  if (f.env.empty() || f.policy.empty()) {
    if (!f.help_config)
      return fail(make_error(ErrorCode::invalid_argument, "mimic train needs --env, --algo and --policy"));
    if (!L::is_one_of(f.algo, L::kAlgos)) {
      return fail(
          make_error(ErrorCode::invalid_argument, "unknown algo '" + f.algo + "'; valid: " + L::join_names(L::kAlgos)));
    }
    std::printf("config keys of algo %s (generic defaults):\n%s", f.algo.c_str(),
                L::make_algo_config(f.algo).describe().c_str());
    return 0;
  }
  if (auto info = reg::env_info(f.env); !info) return fail(info.error());
  auto plan = L::resolve_train(f.env, f.algo, f.policy, f.preset);
  if (!plan) return fail(plan.error());
  return run_plan(*plan, f);
}

int run_main_command(const TrainFlags& f) {
  if (!f.resume.empty() && f.env.empty() && f.task.empty()) return resume_alone(f);
  auto plan = L::resolve_main({f.env, f.train, f.policy, f.task, f.preset});
  if (!plan) return fail(plan.error());
  return run_plan(*plan, f);
}

}  // namespace mimic_cli

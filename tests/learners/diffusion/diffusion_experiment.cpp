// diffusion_experiment: ld::run with key=value overrides of the recipe and run options, for the
// learning measurements in the closing note (independent of the CLI's flag wiring).
//   diffusion_experiment env=reacher-v4 recipe=maniskill sampler=ddim steps=10 seed=1 total_iters=4000
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
import mimic.core;
import mimic.policies;
import mimic.learners.diffusion;

using namespace mimic;
namespace ld = mimic::learners::diffusion;

int main(int argc, char** argv) {
  ld::RunOptions o;
  std::string recipe = "course";
  for (int i = 1; i < argc; ++i) {
    const std::string kv = argv[i];
    if (kv.rfind("recipe=", 0) == 0) recipe = kv.substr(7);
  }
  auto r = ld::recipe_by_name(recipe);
  if (!r) {
    std::fprintf(stderr, "%s\n", r.error().message.c_str());
    return 2;
  }
  o.recipe = *r;
  o.print_tests = false;
  for (int i = 1; i < argc; ++i) {
    const std::string kv = argv[i];
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      std::fprintf(stderr, "key=value expected: %s\n", kv.c_str());
      return 2;
    }
    const std::string k = kv.substr(0, eq), v = kv.substr(eq + 1);
    if (k == "recipe")
      continue;
    else if (k == "env")
      o.env = v;
    else if (k == "expert_mode")
      o.expert_mode = v;
    else if (k == "demos")
      o.demo_episodes = std::stoi(v);
    else if (k == "eval_episodes")
      o.eval_episodes = std::stoi(v);
    else if (k == "sampler")
      o.sampler = *policies::parse_sampler(v);
    else if (k == "steps")
      o.sampling_steps = std::stoi(v);
    else if (k == "seed")
      o.seed = std::stoull(v);
    else if (k == "epochs")
      o.recipe.epochs = std::stoi(v);
    else if (k == "total_iters")
      o.recipe.total_iters = std::stoll(v);
    else if (k == "batch_size")
      o.recipe.batch_size = std::stoi(v);
    else if (k == "lr")
      o.recipe.lr = std::stod(v);
    else if (k == "ema")
      o.recipe.ema = std::stoi(v) != 0;
    else if (k == "minmax")
      o.recipe.minmax_normalize = std::stoi(v) != 0;
    else if (k == "obs_horizon")
      o.recipe.obs_horizon = std::stoi(v);
    else if (k == "pred_horizon")
      o.recipe.pred_horizon = std::stoi(v);
    else if (k == "action_horizon")
      o.recipe.action_horizon = std::stoi(v);
    else if (k == "eval_every")
      o.recipe.eval_every = std::stoll(v);
    else if (k == "warmup_steps")
      o.recipe.warmup_steps = std::stoll(v);
    else {
      std::fprintf(stderr, "unknown key %s\n", k.c_str());
      return 2;
    }
  }
  auto res = ld::run(o, std::cout, std::cerr);
  if (!res) {
    std::fprintf(stderr, "%s\n", res.error().message.c_str());
    return 1;
  }
  int left = 0, right = 0;
  for (std::size_t i = 0; i < res->eval.routes.size(); ++i)
    if (res->eval.success[i]) {
      left += res->eval.routes[i] == "left";
      right += res->eval.routes[i] == "right";
    }
  std::printf("RESULT env=%s seed=%llu success=%.3f left=%d right=%d steps=%lld train_s=%.1f eval_s=%.1f loss=%.4f\n",
              o.env.c_str(), static_cast<unsigned long long>(o.seed), res->eval.success_rate, left, right,
              static_cast<long long>(res->steps), res->train_seconds, res->eval_seconds, res->final_loss);
  return 0;
}

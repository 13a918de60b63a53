// `mimic sweep --env E --algo A --policy P --param key=v1,v2,… [--param …] --seeds 0-4
//  [--caption "…"] [--jobs N] [--out runs/NAME] [train flags…]`: the hyperparameter experiment each
// handout asks for. Every (values, seed) cell is `mimic train … --set key=v --seed s --out
// OUT/cells/…/seed-s` in its own process, at most --jobs at a time (default: the CPUs this process
// may use), so each cell is bitwise the run it would be alone. A rerun reuses cells whose command
// line is unchanged and whose run finished. Writes OUT/sweep.csv, OUT/summary.csv, OUT/sweep.png.
#include "parse_args.h"
#include "sweep.h"

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.registry;
import mimic.learners.common;
import mimic.learners.plot;
import mimic.learners.cli;

namespace {
namespace core = mimic::core;
namespace cli = mimic::learners::cli;
namespace L = mimic::learners;
namespace sw = mimic_cli::sweep;
using core::ErrorCode;
using core::make_error;

core::Expected<sw::Param> parse_param(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == text.size()) {
    return make_error(ErrorCode::invalid_argument, "--param '" + text + "': expected key=v1,v2,...");
  }
  sw::Param p;
  p.key = text.substr(0, eq);
  std::stringstream ss(text.substr(eq + 1));
  std::string v;
  std::set<std::string> seen;
  while (std::getline(ss, v, ',')) {
    if (v.empty()) return make_error(ErrorCode::invalid_argument, "--param '" + text + "': empty value");
    if (!seen.insert(v).second)
      return make_error(ErrorCode::invalid_argument, "--param '" + text + "': value '" + v + "' twice");
    p.values.push_back(v);
  }
  if (p.key == "seed") return make_error(ErrorCode::invalid_argument, "--param seed=...: use --seeds to sweep seeds");
  return p;
}

// "0-4", "0,2,7", "3", "0-2,10".
core::Expected<std::vector<std::int64_t>> parse_seeds(const std::string& text) {
  std::vector<std::int64_t> out;
  std::set<std::int64_t> seen;
  std::stringstream ss(text);
  std::string part;
  auto bad = [&] {
    return make_error(ErrorCode::invalid_argument, "--seeds '" + text + "': expected e.g. 0-4 or 0,1,5");
  };
  while (std::getline(ss, part, ',')) {
    std::int64_t a = 0, b = 0;
    std::size_t used = 0;
    try {
      const auto dash = part.find('-', 1);
      a = std::stoll(part, &used);
      if (dash == std::string::npos) {
        if (used != part.size()) return bad();
        b = a;
      } else {
        if (used != dash) return bad();
        const std::string rest = part.substr(dash + 1);
        b = std::stoll(rest, &used);
        if (used != rest.size() || b < a) return bad();
      }
    } catch (...) {
      return bad();
    }
    if (a < 0 || b - a > 10000) return bad();
    for (std::int64_t s = a; s <= b; ++s) {
      if (seen.insert(s).second) out.push_back(s);
    }
  }
  if (out.empty()) return bad();
  return out;
}

std::string safe_dir_part(const std::string& s) {
  std::string o;
  for (char c : s)
    o += (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_' || c == '+') ? c : '_';
  return o;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

int run(int argc, char** argv) {
  CLI::App app{
      "Run a grid of mimic train cells (parameter values x seeds) in parallel processes; writes a CSV and a "
      "plot of success rate (mean, 95 % interval) against the parameter.",
      "mimic sweep"};
  std::string env, algo, policy, preset, dataset, caption, out, seeds_text = "0-4";
  std::vector<std::string> param_texts, configs, sets, env_params;
  int jobs = 0, expert_episodes = -1;
  app.add_option("--env", env, "environment name (`mimic envs` lists them)")->required();
  app.add_option("--algo", algo, "bc | dagger | reinforce")->required();
  app.add_option("--policy", policy, "mlp | gaussian | autoregressive")->required();
  app.add_option("--param", param_texts, "swept config key and its values, key=v1,v2,... (repeatable: full grid)")
      ->required();
  app.add_option("--seeds", seeds_text, "seeds of every setting: 0-4 (default), 0,1,5, ...");
  app.add_option("--caption", caption, "caption under the plot");
  app.add_option("--jobs", jobs, "parallel processes (default: the CPUs this process may use)");
  app.add_option("--out", out, "sweep folder (default runs/sweep-<env>-<algo>-<policy>-<key>)");
  app.add_option("--preset", preset, "passed to every cell (see mimic train)");
  app.add_option("--dataset", dataset, "passed to every cell");
  app.add_option("--expert-episodes", expert_episodes, "passed to every cell");
  app.add_option("--config", configs, "passed to every cell (repeatable)");
  app.add_option("--set", sets, "fixed config override key=value for every cell (repeatable)");
  app.add_option("--env-param", env_params, "passed to every cell (repeatable)");
  if (auto code = mimic_cli::parse_args(app, argc, argv)) return *code;

  // Everything is validated here, before any process starts or any folder is written.
  std::vector<sw::Param> params;
  for (const auto& t : param_texts) {
    auto p = parse_param(t);
    if (!p) return cli::report(p.error());
    for (const auto& q : params) {
      if (q.key == p->key)
        return cli::report(make_error(ErrorCode::invalid_argument, "--param " + p->key + " given twice"));
    }
    params.push_back(std::move(*p));
  }
  auto seeds = parse_seeds(seeds_text);
  if (!seeds) return cli::report(seeds.error());
  if (jobs < 0) return cli::report(make_error(ErrorCode::invalid_argument, "--jobs must be positive"));
  if (jobs == 0) jobs = sw::available_cpus();
  if (auto info = mimic::envs::registry::env_info(env); !info) return cli::report(info.error());
  auto plan = L::resolve_train(env, algo, policy, preset);
  if (!plan) return cli::report(plan.error());
  {
    L::Config probe = L::make_algo_config(plan->algo, plan->defaults);
    for (const auto& s : sets) {
      if (auto ok = probe.assign(s); !ok) return cli::report(ok.error());
    }
    for (const auto& p : params) {
      for (const auto& v : p.values) {
        L::Config c = probe;
        if (auto ok = c.set(p.key, v); !ok) return cli::report(ok.error().with_context("--param " + p.key));
      }
    }
  }
  if (out.empty()) out = "runs/sweep-" + env + "-" + algo + "-" + policy + "-" + safe_dir_part(params[0].key);

  // The grid: first parameter slowest, seeds fastest.
  std::vector<sw::Cell> cells;
  std::vector<std::size_t> idx(params.size(), 0);
  for (bool more = true; more;) {
    std::vector<std::string> values;
    std::string sub;
    for (std::size_t i = 0; i < params.size(); ++i) {
      values.push_back(params[i].values[idx[i]]);
      sub += (i ? "," : "") + safe_dir_part(params[i].key) + "=" + safe_dir_part(params[i].values[idx[i]]);
    }
    for (std::int64_t s : *seeds) {
      sw::Cell c;
      c.values = values;
      c.seed = s;
      c.dir = out + "/cells/" + sub + "/seed-" + std::to_string(s);
      c.argv = {"mimic", "train", "--env", env, "--algo", algo, "--policy", policy};
      if (!preset.empty()) c.argv.insert(c.argv.end(), {"--preset", preset});
      if (!dataset.empty()) c.argv.insert(c.argv.end(), {"--dataset", dataset});
      if (expert_episodes >= 0) c.argv.insert(c.argv.end(), {"--expert-episodes", std::to_string(expert_episodes)});
      for (const auto& f : configs) c.argv.insert(c.argv.end(), {"--config", f});
      for (const auto& e : env_params) c.argv.insert(c.argv.end(), {"--env-param", e});
      for (const auto& st : sets) c.argv.insert(c.argv.end(), {"--set", st});
      for (std::size_t i = 0; i < params.size(); ++i)
        c.argv.insert(c.argv.end(), {"--set", params[i].key + "=" + values[i]});
      c.argv.insert(c.argv.end(), {"--seed", std::to_string(s), "--out", c.dir});
      cells.push_back(std::move(c));
    }
    std::size_t i = params.size();
    while (i > 0) {
      --i;
      if (++idx[i] < params[i].values.size()) break;
      idx[i] = 0;
      if (i == 0) more = false;
    }
  }

  // Reuse a finished cell whose recorded command is this one.
  int reused = 0;
  for (auto& c : cells) {
    std::string cmd;
    for (std::size_t a = 1; a < c.argv.size(); ++a) cmd += (a > 1 ? "\n" : "") + c.argv[a];
    cmd += "\n";
    if (std::filesystem::exists(c.dir + "/eval.json") && read_all(c.dir + "/command.txt") == cmd &&
        sw::read_cell_result(c)) {
      c.reused = true;
      c.status = 0;
      ++reused;
    }
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec)
    return cli::report(make_error(ErrorCode::io, "cannot create sweep folder: " + ec.message()).with_context(out));
  std::fprintf(stderr, "sweep: %zu cells (%zu settings x %zu seeds), %d reused, %d parallel jobs, into %s\n",
               cells.size(), cells.size() / seeds->size(), seeds->size(), reused, jobs, out.c_str());
  const bool started = sw::run_cells(cells, jobs, params);
  // Each cell is a full run folder; draw its loss/success PNGs unless its run already did.
  for (const auto& c : cells) {
    if (c.ok && !std::filesystem::exists(c.dir + "/loss.png")) {
      if (auto ok = mimic::learners::plot::write_run_plots(c.dir); !ok) {
        std::fprintf(stderr, "sweep: %s\n", ok.error().describe().c_str());
      }
    }
  }

  std::string title = "success rate vs " + params[0].key + ": " + env + " · " + algo + " · " + policy;
  if (caption.empty()) {
    caption = "Each point: mean success rate over seeds " + seeds_text +
              " (final evaluation of each run); bars: 95 % "
              "interval (Student t over seeds; Wilson over episodes for a single seed).";
  }
  const int status = sw::write_report(out, params, cells, caption, title);
  if (status != 0) return status;
  int failed = 0;
  for (const auto& c : cells) failed += c.ok ? 0 : 1;
  if (failed > 0 || !started) {
    std::fprintf(stderr, "sweep: %d of %zu cells failed (see their stderr.txt)\n", failed, cells.size());
    return 1;
  }
  return 0;
}

[[maybe_unused]] const bool kAdded =
    cli::add_command({"sweep", "run a parameter x seed grid of training runs in parallel; CSV + success plot", &run});

}  // namespace

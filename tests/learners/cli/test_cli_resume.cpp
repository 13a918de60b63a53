// `--resume runs/NAME`: a run killed with SIGKILL at a random point (after a random progress line,
// while it keeps training) and resumed ends bitwise equal to the same run never interrupted —
// weights, metrics.csv, eval.json and the summary lines — for BC, DAgger, REINFORCE and diffusion.
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "extras_fixture.h"

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Starts mimic with stdout+stderr on one pipe, reads lines until the `kill_after`-th line
// containing `marker`, then SIGKILLs it. Returns false if it ended first.
bool run_and_kill(const std::vector<std::string>& args, const std::string& marker, int kill_after) {
  int fds[2];
  if (::pipe(fds) != 0) return false;
  std::vector<std::string> all = {run_mimic::binary()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 1);
  posix_spawn_file_actions_adddup2(&fa, fds[1], 2);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  pid_t pid = -1;
  const bool spawned = ::posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ) == 0;
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[1]);
  if (!spawned) return false;
  std::FILE* in = ::fdopen(fds[0], "r");
  int seen = 0;
  bool killed = false;
  char line[4096];
  while (std::fgets(line, sizeof line, in)) {
    if (std::string(line).find(marker) != std::string::npos && ++seen == kill_after) {
      ::kill(pid, SIGKILL);
      killed = true;
      break;
    }
  }
  std::fclose(in);
  int st = 0;
  ::waitpid(pid, &st, 0);
  return killed && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
}

std::string summary(const std::string& out) { return out.substr(out.find("Success rate:")); }

void check_resume(const std::string& name, std::vector<std::string> args, const std::string& marker, int lo, int hi,
                  const std::string& every = "1") {
  std::mt19937 gen(std::random_device{}());
  const int kill_after = std::uniform_int_distribution<int>(lo, hi)(gen);
  SCOPED_TRACE(name + ": killed after progress line " + std::to_string(kill_after));
  const auto killed = extras::scratch() / (name + "-killed");
  const auto whole = extras::scratch() / (name + "-whole");
  auto with_out = [&](const fs::path& dir, bool snapshots) {
    auto a = args;
    if (snapshots) a.insert(a.end(), {"--resume-every", every});
    a.insert(a.end(), {"--out", dir.string()});
    return a;
  };
  ASSERT_TRUE(run_and_kill(with_out(killed, true), marker, kill_after));
  ASSERT_TRUE(fs::exists(killed / "resume.ckpt"));
  ASSERT_FALSE(fs::exists(killed / "final.ckpt"));  // killed mid-run
  const auto resumed = run_mimic::run({"train", "--resume", killed.string()});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming"), std::string::npos) << resumed.err;
  EXPECT_FALSE(fs::exists(killed / "resume.ckpt"));  // a finished run has no snapshot

  const auto once = run_mimic::run(with_out(whole, false));
  ASSERT_EQ(once.status, 0) << once.err;
  // Checkpoints are compared as bytes (no dump of binary data on failure).
  for (const char* file : {"final.ckpt", "best.ckpt"}) {
    EXPECT_TRUE(extras::slurp(killed / file) == extras::slurp(whole / file)) << file << " differs";
  }
  EXPECT_EQ(extras::slurp(killed / "metrics.csv"), extras::slurp(whole / "metrics.csv"));
  EXPECT_NE(extras::slurp(killed / "metrics.csv").find("\n-1,-1,"), std::string::npos);  // written, with the final row
  EXPECT_EQ(extras::slurp(killed / "eval.json"), extras::slurp(whole / "eval.json"));
  EXPECT_EQ(summary(resumed.out), summary(once.out));
  // Resuming a finished run is bad input.
  const auto again = run_mimic::run({"main", "--resume", killed.string()});
  EXPECT_EQ(again.status, 2);
  EXPECT_NE(again.err.find("finished"), std::string::npos) << again.err;
}

}  // namespace

TEST(CliResume, BehaviourCloningKilledAndResumedIsBitwiseTheWholeRun) {
  check_resume("bc",
               {"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "gaussian", "--expert-episodes", "4",
                "--set", "num_epochs=300", "--set", "eval_every=40", "--set", "eval_episodes=10"},
               "bc: epoch", 1, 8);
}

TEST(CliResume, DaggerKilledAndResumedIsBitwiseTheWholeRun) {
  check_resume(
      "dagger",
      {"train", "--env", "reacher-v4", "--algo", "dagger", "--policy", "gaussian", "--expert-episodes", "2", "--set",
       "num_dagger_iters=8", "--set", "epochs_per_iter=5", "--set", "eval_every=3", "--set", "eval_episodes=10"},
      "dagger: round", 1, 6);
}

TEST(CliResume, ReinforceKilledAndResumedIsBitwiseTheWholeRun) {
  // Killed after a random one of the first 7 of the 10 plain progress lines ("reinforce: iteration
  // N/40", stderr, flushed, printed after iteration N's snapshot): at iteration <= 28 of 40, so at
  // least 12 iterations remain when the kill lands. (The handout's "Episode:" lines go to stdout,
  // which is block-buffered on a pipe and reached the test only once training had ended, so a kill
  // keyed on them raced with the run's end.)
  check_resume("reinforce",
               {"main", "--task", "policy_gradient", "--set", "num_iters=40", "--set", "num_trajs=30", "--set",
                "log_every=1", "--set", "eval_every=7", "--set", "eval_episodes=10"},
               "reinforce: iteration", 1, 7);
}

TEST(CliResume, DiffusionKilledAndResumedIsBitwiseTheWholeRun) {
  // The maniskill recipe (EMA, warmup-cosine LR, periodic evaluation with best.ckpt) on a small
  // network: 80 steps, a snapshot every 4, killed after a random "diffusion: step" line (one per
  // 4 steps), so the resumed run restarts mid-epoch with EMA, AdamW and the batch stream restored.
  check_resume("diffusion",
               {"train",
                "--env",
                "reacher-v4",
                "--algo",
                "diffusion",
                "--policy",
                "diffusion",
                "--recipe",
                "maniskill",
                "--expert-episodes",
                "4",
                "--set",
                "total_iters=80",
                "--set",
                "batch_size=16",
                "--set",
                "down_dims=16,32",
                "--set",
                "embed_dim=16",
                "--set",
                "eval_every=30",
                "--set",
                "periodic_eval_episodes=3",
                "--set",
                "eval_episodes=5",
                "--sampler",
                "ddim",
                "--sampling-steps",
                "3"},
               "diffusion: step", 2, 18, "4");
}

TEST(CliResume, BadResumeIsExitTwo) {
  const auto missing = (extras::scratch() / "never-ran").string();
  auto r = run_mimic::run({"train", "--resume", missing});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(missing), std::string::npos) << r.err;
  // Other flags than the run was started with are refused, not silently mixed.
  const auto dir = extras::scratch() / "resume-flags";
  ASSERT_TRUE(run_and_kill({"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "gaussian", "--expert-episodes",
                            "4", "--set", "num_epochs=300", "--resume-every", "1", "--out", dir.string()},
                           "bc: epoch", 1));
  r = run_mimic::run({"train", "--env", "reacher-v4", "--algo", "bc", "--policy", "mlp", "--resume", dir.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("other flags"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "final.ckpt"));
}

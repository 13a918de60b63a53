// End-to-end checks of `mimic main` / `mimic train` / `mimic eval` on short runs (unit label):
// the run folder, the summary printed once, eval reproducing the final evaluation, bad input.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

namespace {
struct Output {
  std::string out;
  std::string err;
  int code = -1;
};

Output run(const std::string& args) {
  const std::string dir = std::string(MIMIC_BINARY_DIR) + "/cli-train-test";
  std::filesystem::create_directories(dir);
  // ctest runs the cases of this file in parallel: one stderr file per call.
  static int calls = 0;
  const std::string err_file = dir + "/stderr-" + std::to_string(getpid()) + "-" + std::to_string(calls++) + ".txt";
  const std::string cmd = "cd " + dir + " && " + std::string(MIMIC_BINARY_DIR) + "/mimic " + args + " 2>" + err_file;
  Output o;
  std::FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) o.out.append(buf, n);
  const int status = pclose(pipe);
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  o.err = ss.str();
  return o;
}

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

std::string summary(const std::string& out) { return out.substr(out.find("Success rate:")); }
}  // namespace

TEST(CliTrain, MainWritesTheRunFolderAndEvalReproducesIt) {
  const std::string dir = std::string(MIMIC_BINARY_DIR) + "/cli-train-test/runs/short";
  std::filesystem::remove_all(dir);
  const auto r =
      run("main --env reacher --train behavior_cloning --policy gaussian --set num_epochs=20 "
          "--set eval_episodes=10 --set eval_every=10 --set eval_every_episodes=5 --out runs/short");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 17), "using device cpu\n");
  EXPECT_EQ(count(r.out, "Success rate:  "), 1);
  EXPECT_EQ(count(r.out, "Average reward (success only):  "), 1);
  EXPECT_EQ(count(r.out, "\ntest 9, success "), 1);
  EXPECT_EQ(count(r.out, "[19] loss: "), 1);
  EXPECT_EQ(count(r.err, "[periodic eval] epoch 10 "), 1);  // periodic evaluations use another prefix, on stderr
  for (const char* f : {"config.json", "metrics.csv", "eval.json", "final.ckpt", "best.ckpt",
                        "gaussian_reacher_behavior_cloning_final.ckpt"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + f)) << f;
  }
  const auto e = run("eval --checkpoint runs/short/final.ckpt --episodes 10 --quiet");
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(e.out.substr(0, summary(r.out).size()), summary(r.out));
  EXPECT_EQ(count(e.out, "95% Wilson interval:  ["), 1);
  // Same seed, same run: bitwise the same weights.
  const auto again =
      run("main --env reacher --train behavior_cloning --policy gaussian --set num_epochs=20 "
          "--set eval_episodes=10 --out runs/short2");
  ASSERT_EQ(again.code, 0);
  std::ifstream a(dir + "/final.ckpt", std::ios::binary), b(dir + "2/final.ckpt", std::ios::binary);
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
}

TEST(CliTrain, BadInputIsOneLineAndExitTwoAndWritesNothing) {
  const std::string dir = std::string(MIMIC_BINARY_DIR) + "/cli-train-test/runs/bad";
  std::filesystem::remove_all(dir);
  auto env = run("train --env cartpole --algo bc --policy mlp --out runs/bad");
  EXPECT_EQ(env.code, 2);
  EXPECT_EQ(env.err.rfind("unknown env 'cartpole'; valid: reacher, reacher-v4, ", 0), 0u) << env.err;
  EXPECT_EQ(count(env.err, "\n"), 1);
  auto key = run("main --env reacher --set num_epoch=3 --out runs/bad");
  EXPECT_EQ(key.code, 2);
  EXPECT_NE(key.err.find("unknown config key 'num_epoch' for algo bc; valid: seed, "), std::string::npos);
  auto ckpt = run("eval --checkpoint missing/final.ckpt");
  EXPECT_EQ(ckpt.code, 2);
  EXPECT_NE(ckpt.err.find("missing/final.ckpt"), std::string::npos);
  auto data = run("train --env pointmaze-course --algo bc --policy gaussian --dataset " + std::string(MIMIC_TESTDATA) +
                  "/course/reacher_expert_data.npz --out runs/bad");
  EXPECT_EQ(data.code, 2);
  EXPECT_NE(data.err.find("obs_dim 11 != env obs_dim 4"), std::string::npos) << data.err;
  EXPECT_FALSE(std::filesystem::exists(dir));
}

TEST(CliTrain, CourseDatasetTrainsTheReacherAlias) {
  const auto r =
      run("main --env reacher --train behavior_cloning --policy gaussian --set num_epochs=3 --set eval_episodes=5 "
          "--dataset " +
          std::string(MIMIC_TESTDATA) + "/course/reacher_expert_data.npz --out runs/npz");
  ASSERT_EQ(r.code, 0) << r.err;
  // 250 course transitions // 32 = 7 batches; the handout's first loss is 1.82 (same data, other init).
  const auto pos = r.out.find("[0] loss: ");
  ASSERT_NE(pos, std::string::npos);
  const double first = std::stod(r.out.substr(pos + 10, 10));
  EXPECT_GT(first, 1.5);
  EXPECT_LT(first, 2.2);
}

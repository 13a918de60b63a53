// `mimic eval` on a pointmaze-course checkpoint reports the route split of its successful episodes
// on stderr (the line a training run prints after its final evaluation); stdout keeps only the
// summary and Wilson lines. Envs without routes (reacher) print no route line.
#include <gtest/gtest.h>

#include "extras_fixture.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// The line of `text` that starts with `prefix` ("" when there is none).
std::string line_with(const std::string& text, const std::string& prefix) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) == 0) return line;
  }
  return {};
}

// "routes of successful episodes: left 3, right 2" -> 5 ("none" -> 0); -1 when malformed.
int route_total(const std::string& line) {
  const std::string head = "routes of successful episodes:";
  if (line.rfind(head, 0) != 0) return -1;
  const std::string rest = line.substr(head.size());
  if (rest == " none") return 0;
  int total = 0;
  std::istringstream in(rest);
  for (std::string item; std::getline(in, item, ',');) {
    std::istringstream words(item);
    std::string route;
    int n = -1;
    if (!(words >> route >> n) || n < 0) return -1;
    total += n;
  }
  return total;
}

// Successes from the summary: round(success rate x episodes).
int successes(const std::string& out, int episodes) {
  const std::string rate = line_with(out, "Success rate:  ");
  if (rate.empty()) return -1;
  return static_cast<int>(std::lround(std::atof(rate.c_str() + 15) * episodes));
}

}  // namespace

TEST(CliEval, PointmazeCheckpointReportsTheRouteSplitOfItsSuccesses) {
  // A second or two: 100 two-route demonstrations, 20 epochs, 12 evaluation episodes; the
  // autoregressive policy already reaches the goal along both corridors now and then.
  const auto dir = extras::scratch() / "eval-two-route";
  const auto train =
      run_mimic::run({"train", "--env", "pointmaze-course", "--algo", "bc", "--policy", "autoregressive",
                      "--expert-episodes", "100", "--set", "expert_mode=two-route", "--set", "num_epochs=20", "--set",
                      "eval_episodes=12", "--seed", "3", "--out", dir.string()});
  ASSERT_EQ(train.status, 0) << train.err;
  const std::string trained_routes = line_with(train.err, "routes of successful episodes:");
  ASSERT_FALSE(trained_routes.empty()) << train.err;

  // The run's seed reproduces its final evaluation, route line included.
  const auto r = run_mimic::run({"eval", "--checkpoint", (dir / "final.ckpt").string(), "--seed", "3", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string routes = line_with(r.err, "routes of successful episodes:");
  ASSERT_FALSE(routes.empty()) << r.err;
  EXPECT_EQ(routes, trained_routes);
  const int succeeded = successes(r.out, 12);
  ASSERT_GT(succeeded, 0) << "the check needs successful episodes:\n" << r.out;
  EXPECT_EQ(route_total(routes), succeeded) << routes << "\n" << r.out;
  EXPECT_EQ(r.out.find("routes"), std::string::npos) << r.out;  // stdout: summary + Wilson only
  EXPECT_FALSE(line_with(r.out, "Success rate 95% Wilson interval:  ").empty()) << r.out;

  // Another seed: another evaluation, the counts still add up to its successes.
  const auto other = run_mimic::run(
      {"eval", "--checkpoint", (dir / "final.ckpt").string(), "--seed", "4", "--quiet", "--episodes", "10"});
  ASSERT_EQ(other.status, 0) << other.err;
  EXPECT_EQ(route_total(line_with(other.err, "routes of successful episodes:")), successes(other.out, 10)) << other.err;
}

TEST(CliEval, ReacherPrintsNoRouteLine) {
  const auto run = extras::tiny_run("gaussian", "eval-reacher");
  const auto r = run_mimic::run({"eval", "--checkpoint", (run / "final.ckpt").string(), "--episodes", "4"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(line_with(r.out, "Success rate:  ").empty()) << r.out;
  EXPECT_EQ(r.err.find("routes"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("routes"), std::string::npos) << r.out;
}

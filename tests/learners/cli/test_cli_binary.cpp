#include <gtest/gtest.h>

#include "run_mimic.h"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.envs.registry;
import mimic.learners.cli;

namespace envs = mimic::envs;
namespace reg = mimic::envs::registry;
namespace cli = mimic::learners::cli;
using nlohmann::json;

namespace {

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// Bad input: exit 2, nothing on stdout, exactly one line on stderr, containing `needle`.
void expect_bad_input(const std::vector<std::string>& args, const std::string& needle) {
  const auto r = run_mimic::run(args);
  std::string joined;
  for (const auto& a : args) joined += a + " ";
  EXPECT_EQ(r.status, 2) << joined << r.err;
  EXPECT_EQ(r.out, "") << joined;
  EXPECT_EQ(lines(r.err), 1) << joined << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << joined << "\n" << r.err;
}

}  // namespace

TEST(CliBinary, HelpListsEveryCommandAndEveryFlag) {
  const auto top = run_mimic::run({"--help"});
  EXPECT_EQ(top.status, 0);
  for (const auto& c : cli::commands()) (void)c;  // the binary's table is its own; check by name
  for (const char* name : {"envs", "serve", "render"})
    EXPECT_NE(top.out.find(std::string("  ") + name), std::string::npos) << name;
  const auto serve = run_mimic::run({"serve", "--help"});
  EXPECT_EQ(serve.status, 0);
  for (const char* flag : {"--env", "--expert-mode", "--noise", "--seed", "--max-steps", "--env-param"}) {
    EXPECT_NE(serve.out.find(flag), std::string::npos) << flag;
  }
  const auto render = run_mimic::run({"render", "--help"});
  for (const char* flag : {"--env", "--expert", "--episodes", "--seed", "--out", "--size", "--fps"}) {
    EXPECT_NE(render.out.find(flag), std::string::npos) << flag;
  }
  EXPECT_EQ(run_mimic::run({"help", "serve"}).out, serve.out);
}

// The binary's env list comes from self-registering object files, which a linker drops unless
// they are linked as objects: `mimic envs` must list exactly what this test binary registered.
TEST(CliBinary, EnvsListsEveryRegisteredEnv) {
  const auto names = reg::env_names();
  ASSERT_FALSE(names.empty());
  std::string expected;
  for (const std::string& name : names) expected += name + "\n";
  const auto r = run_mimic::run({"envs", "--names"});
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, expected);
}

TEST(CliBinary, BadInputIsExitTwoAndOneLine) {
  const auto names = reg::env_names();
  std::string valid = cli::join(names);
  expect_bad_input({"fly"}, "unknown command 'fly'; valid: ");
  expect_bad_input({"serve", "--env", "X"},
                   "unknown env 'X'; valid: " + (names.empty() ? std::string("(none") : valid));
  expect_bad_input({"serve"}, "--env is required");
  expect_bad_input({"render", "--env", "X", "--out", "a.mp4", "--bogus"}, "--bogus");
  expect_bad_input({"render", "--env", "X", "--out", "a.avi"}, "out a.avi: unknown output kind; valid: a .mp4 file");
  expect_bad_input({"render", "--env", "X", "--out", "a.mp4", "--episodes", "zero"}, "--episodes");
  if (!names.empty()) {
    expect_bad_input({"serve", "--env", names[0], "--expert-mode", "psychic"}, "unknown expert mode 'psychic'");
    expect_bad_input({"serve", "--env", names[0], "--env-param", "nope=1"}, "unknown option 'nope=1' for env");
  }
}

// serve runs the same env implementation as the batched API: a 50-step trajectory through the
// protocol (numbers as 17-digit text) equals env 0 of a batched run bit for bit.
TEST(CliBinary, ServeTrajectoryIsBitwiseTheBatchedOne) {
  const auto names = reg::env_names();
  if (names.empty()) GTEST_SKIP() << "no env module built yet";
  for (const std::string& name : names) {
    run_mimic::Session s({"serve", "--env", name});
    ASSERT_TRUE(s.ok());
    auto env = reg::make_env(name);
    ASSERT_TRUE(env.has_value());
    const envs::EnvSpec& spec = (*env)->spec();
    auto d = (*env)->make_data(3);
    (*env)->reset(d, 11);
    json r = json::parse(s.ask(R"({"cmd":"reset","seed":11})"));
    ASSERT_EQ(r["ok"], true) << name;
    ASSERT_EQ(r["obs"].get<std::vector<double>>(),
              std::vector<double>((*env)->obs(d, 0).begin(), (*env)->obs(d, 0).end()));
    mimic::core::Rng rng(2024);
    std::vector<double> actions(static_cast<std::size_t>(3 * spec.act_dim));
    for (int t = 0; t < 50; ++t) {
      envs::random_actions(spec, rng, actions, 0.3);
      (*env)->step(d, actions);
      std::string req = R"({"cmd":"step","action":[)";
      for (int j = 0; j < spec.act_dim; ++j)
        req += (j ? "," : "") + cli::json_number(actions[static_cast<std::size_t>(j)]);
      r = json::parse(s.ask(req + "]}"));
      ASSERT_EQ(r["ok"], true) << name << " " << r;
      const std::vector<double> obs((*env)->obs(d, 0).begin(), (*env)->obs(d, 0).end());
      ASSERT_EQ(r["obs"].get<std::vector<double>>(), obs) << name << " step " << t;
      ASSERT_EQ(r["reward"].get<double>(), d.reward[0]) << name << " step " << t;
      ASSERT_EQ(r["terminated"].get<bool>(), d.terminated[0] != 0);
      ASSERT_EQ(r["truncated"].get<bool>(), d.truncated[0] != 0);
      ASSERT_EQ(r["info"]["success"].get<bool>(), d.success[0] != 0);
    }
    r = json::parse(s.ask(R"({"cmd":"get_state"})"));
    EXPECT_EQ(r["qpos"].get<std::vector<double>>(), std::vector<double>(d.qpos.begin(), d.qpos.begin() + spec.nq));
    EXPECT_EQ(r["qvel"].get<std::vector<double>>(), std::vector<double>(d.qvel.begin(), d.qvel.begin() + spec.nv));
    EXPECT_EQ(s.ask(R"({"cmd":"close"})"), R"({"ok":true})");
    EXPECT_EQ(s.finish(), 0);
    EXPECT_EQ(s.trailing_output(), "") << "nothing on stdout but replies";
  }
}

TEST(CliBinary, ServeAnswersEveryLineAndSurvivesGarbage) {
  const auto names = reg::env_names();
  if (names.empty()) GTEST_SKIP() << "no env module built yet";
  const std::string input =
      "{\"cmd\":\"spec\"}\nnot json\n{\"cmd\":\"reset\",\"seed\":1}\n{\"cmd\":\"step\"}\n"
      "{\"cmd\":\"expert\"}\n{\"cmd\":\"get_state\"}\n";
  const auto r = run_mimic::run({"serve", "--env", names[0]}, input);  // EOF without close: exit 0
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.err, "");
  ASSERT_EQ(lines(r.out), 6) << r.out;
  std::vector<json> replies;
  for (std::size_t a = 0, b; (b = r.out.find('\n', a)) != std::string::npos; a = b + 1) {
    replies.push_back(json::parse(r.out.substr(a, b - a)));
  }
  EXPECT_EQ(replies[0]["env"], names[0]);
  EXPECT_EQ(replies[1]["ok"], false);
  EXPECT_EQ(replies[2]["ok"], true);
  EXPECT_EQ(replies[3]["error"], "missing \"action\"");
  EXPECT_EQ(replies[4]["ok"], true) << replies[4];
  EXPECT_EQ(replies[5]["ok"], true);
}

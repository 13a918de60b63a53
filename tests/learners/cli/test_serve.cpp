#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <vector>
import mimic.core;
import mimic.envs.api;
import mimic.learners.cli;

namespace cli = mimic::learners::cli;
namespace envs = mimic::envs;
using nlohmann::json;

namespace {

// A protocol fixture, not a registry env: a 2-D damped point chasing a goal stored in aux[0:2].
class Point final : public envs::Env {
 public:
  Point() {
    spec_.name = "test-point";
    spec_.obs_dim = 4;
    spec_.act_dim = 2;
    spec_.nq = 2;
    spec_.nv = 2;
    spec_.aux_dim = 3;  // goal x, y and a scratch slot the protocol must not touch
    spec_.act_low = {-1, -1};
    spec_.act_high = {1, 1};
    spec_.max_steps = 5;
    spec_.dt = 0.1;
    spec_.reward_terms = {"reward_dist", "reward_ctrl"};
  }
  const envs::EnvSpec& spec() const override { return spec_; }
  void step(envs::EnvData& d, std::span<const double> a) const override {
    envs::flag_nonfinite_actions(spec_, d, a);
    for (int i = 0; i < d.n_envs; ++i) {
      if (d.invalid[i]) continue;
      double ctrl = 0;
      for (int k = 0; k < 2; ++k) {
        const double u = std::clamp(a[i * 2 + k], -1.0, 1.0);
        ctrl += a[i * 2 + k] * a[i * 2 + k];
        d.qvel[i * 2 + k] = 0.9 * d.qvel[i * 2 + k] + 0.1 * u;
        d.qpos[i * 2 + k] += 0.1 * d.qvel[i * 2 + k];
      }
      finish(d, i);
      d.reward_terms[i * 2] = -d.distance[i];
      d.reward_terms[i * 2 + 1] = -ctrl;
      d.reward[i] = -d.distance[i] - ctrl;
      d.terminated[i] = d.success[i];
    }
    envs::finish_step(*this, d);
  }
  void set_state(envs::EnvData& d, int i, std::span<const double> q, std::span<const double> v,
                 std::span<const double> aux) const override {
    for (int k = 0; k < 2; ++k) {
      d.qpos[i * 2 + k] = q[k];
      d.qvel[i * 2 + k] = v[k];
    }
    if (!aux.empty()) {
      for (int k = 0; k < 3; ++k) d.aux[i * 3 + k] = aux[k];
    }
    finish(d, i);
  }

 protected:
  void reset_model(envs::EnvData& d, int i, mimic::core::Rng& rng) const override {
    for (int k = 0; k < 2; ++k) {
      d.qpos[i * 2 + k] = rng.uniform(-1, 1);
      d.qvel[i * 2 + k] = 0;
      d.aux[i * 3 + k] = rng.uniform(-1, 1);
    }
    d.aux[i * 3 + 2] = 42;
    finish(d, i);
  }

 private:
  void finish(envs::EnvData& d, int i) const {
    for (int k = 0; k < 2; ++k) {
      d.obs[i * 4 + k] = d.qpos[i * 2 + k];
      d.obs[i * 4 + 2 + k] = d.qvel[i * 2 + k];
    }
    d.distance[i] = std::hypot(d.qpos[i * 2] - d.aux[i * 3], d.qpos[i * 2 + 1] - d.aux[i * 3 + 1]);
    d.success[i] = d.distance[i] < 0.05;
  }
  envs::EnvSpec spec_;
};

// Proportional expert that counts begin_episode calls (the protocol must call it).
class Toward final : public envs::Expert {
 public:
  explicit Toward(int* begins) : begins_(begins) {}
  void prepare(int, std::uint64_t) override {}
  void begin_episode(int, std::span<const double>) override { ++*begins_; }
  void act(int, std::span<const double> obs, std::span<double> action) override {
    action[0] = -obs[0];
    action[1] = -obs[1];
  }

 private:
  int* begins_;
};

cli::ServeSession make_session(int* begins = nullptr, bool with_goal = true) {
  cli::ServeTarget t;
  t.env = std::make_unique<Point>();
  if (begins) t.expert = std::make_unique<Toward>(begins);
  t.no_expert_reason = "env test-point has no scripted expert";
  t.goal_offset = with_goal ? 0 : -1;
  return cli::ServeSession(std::move(t));
}

json ask(cli::ServeSession& s, const std::string& line) {
  const std::string reply = s.handle(line);
  EXPECT_EQ(reply.find('\n'), std::string::npos);
  return json::parse(reply);
}

}  // namespace

TEST(Serve, SpecListsSizesAndBounds) {
  auto s = make_session();
  const json r = ask(s, R"({"cmd":"spec"})");
  EXPECT_EQ(r["ok"], true);
  EXPECT_EQ(r["env"], "test-point");
  EXPECT_EQ(r["obs_dim"], 4);
  EXPECT_EQ(r["act_dim"], 2);
  EXPECT_EQ(r["act_low"], json::array({-1, -1}));
  EXPECT_EQ(r["act_high"], json::array({1, 1}));
  EXPECT_EQ(r["max_steps"], 5);
}

TEST(Serve, TrajectoryIsBitwiseTheBatchedOne) {
  auto s = make_session();
  Point env;
  auto d = env.make_data(3);  // env 0 of a batch of 3: the batch must not change env 0
  env.reset(d, 7);
  json r = ask(s, R"({"cmd":"reset","seed":7})");
  std::vector<double> obs0(env.obs(d, 0).begin(), env.obs(d, 0).end());
  EXPECT_EQ(r["obs"].get<std::vector<double>>(), obs0);
  mimic::core::Rng rng(3);
  for (int t = 0; t < 4; ++t) {
    std::vector<double> actions(6);
    envs::random_actions(env.spec(), rng, actions, 1.3);
    env.step(d, actions);
    json req = {{"cmd", "step"}, {"action", {actions[0], actions[1]}}};
    // Through the 17-digit text form, as a client sends it.
    std::ostringstream text;
    text << R"({"cmd":"step","action":[)" << cli::json_number(actions[0]) << "," << cli::json_number(actions[1])
         << "]}";
    r = ask(s, text.str());
    ASSERT_EQ(r["ok"], true);
    EXPECT_EQ(r["obs"].get<std::vector<double>>(), std::vector<double>(env.obs(d, 0).begin(), env.obs(d, 0).end()));
    EXPECT_EQ(r["reward"].get<double>(), d.reward[0]);
    EXPECT_EQ(r["terminated"].get<bool>(), d.terminated[0] != 0);
    EXPECT_EQ(r["truncated"].get<bool>(), d.truncated[0] != 0);
    EXPECT_EQ(r["info"]["success"].get<bool>(), d.success[0] != 0);
    EXPECT_EQ(r["info"]["reward_ctrl"].get<double>(), d.reward_terms[1]);
  }
}

TEST(Serve, StateRoundTripsWithGoalAndKeepsOtherAux) {
  auto s = make_session();
  ask(s, R"({"cmd":"reset","seed":1})");
  json r = ask(s, R"({"cmd":"set_state","qpos":[0.25,-0.5],"qvel":[0.125,0],"goal":[0.25,-0.5]})");
  ASSERT_EQ(r["ok"], true) << r;
  EXPECT_EQ(r["obs"], json::parse("[0.25,-0.5,0.125,0]"));
  r = ask(s, R"({"cmd":"get_state"})");
  EXPECT_EQ(r["qpos"], json::parse("[0.25,-0.5]"));
  EXPECT_EQ(r["qvel"], json::parse("[0.125,0]"));
  EXPECT_EQ(r["goal"], json::parse("[0.25,-0.5]"));
  r = ask(s, R"({"cmd":"step","action":[0,0]})");
  EXPECT_EQ(r["info"]["success"], true);
}

TEST(Serve, ErrorsKeepTheSessionRunning) {
  int begins = 0;
  auto s = make_session(&begins);
  auto error_of = [&](const std::string& line) {
    const json r = ask(s, line);
    EXPECT_EQ(r["ok"], false) << line;
    return r["error"].get<std::string>();
  };
  EXPECT_EQ(error_of("{not json"), "malformed JSON");
  EXPECT_EQ(error_of("[1,2]"), "a request must be a JSON object");
  EXPECT_EQ(error_of(R"({"cmd":"fly"})"),
            "unknown cmd 'fly'; valid: spec, reset, step, get_state, set_state, expert, policy, close");
  EXPECT_NE(error_of(R"({"cmd":"step","action":[0,0]})").find("before reset"), std::string::npos);
  EXPECT_EQ(error_of(R"({"cmd":"reset","seed":-1})"), "\"seed\" must be a non-negative integer");
  ask(s, R"({"cmd":"reset","seed":2})");
  EXPECT_EQ(begins, 1);
  EXPECT_EQ(error_of(R"({"cmd":"step","action":[0]})"), "\"action\" has 1 numbers, expected 2");
  EXPECT_EQ(error_of(R"({"cmd":"step","action":[0,"x"]})"), "\"action\"[1] is not a number");
  EXPECT_EQ(error_of(R"({"cmd":"set_state","qpos":[0,0]})"), "missing \"qvel\"");
  const json ok = ask(s, R"({"cmd":"expert"})");
  EXPECT_EQ(ok["ok"], true);
  EXPECT_EQ(ok["action"].size(), 2u);
  EXPECT_FALSE(s.closed());
  EXPECT_EQ(ask(s, R"({"cmd":"close"})"), json::parse(R"({"ok":true})"));
  EXPECT_TRUE(s.closed());
}

TEST(Serve, NoExpertAndNoGoalAreErrorReplies) {
  auto s = make_session(nullptr, false);
  ask(s, R"({"cmd":"reset"})");
  json r = ask(s, R"({"cmd":"expert"})");
  EXPECT_EQ(r["error"], "env test-point has no scripted expert");
  r = ask(s, R"({"cmd":"set_state","qpos":[0,0],"qvel":[0,0],"goal":[1,1]})");
  EXPECT_EQ(r["error"], "env test-point has no goal");
  EXPECT_FALSE(ask(s, R"({"cmd":"get_state"})").contains("goal"));
}

TEST(Serve, LinesOneReplyEachAndStopAtClose) {
  auto s = make_session();
  std::istringstream in("{\"cmd\":\"spec\"}\r\n\nbad\n{\"cmd\":\"close\"}\n{\"cmd\":\"spec\"}\n");
  std::ostringstream out;
  EXPECT_EQ(cli::serve_lines(s, in, out), 0);
  std::istringstream replies(out.str());
  std::vector<std::string> lines;
  for (std::string l; std::getline(replies, l);) lines.push_back(l);
  ASSERT_EQ(lines.size(), 4u) << out.str();  // spec, empty line, bad, close; nothing after close
  EXPECT_EQ(json::parse(lines[1])["ok"], false);
  EXPECT_EQ(lines[3], R"({"ok":true})");
}

TEST(Serve, PolicyCommandActsAndStartsAnEpisodeOnEveryResetAndSetState) {
  int expert_begins = 0, policy_begins = 0;
  cli::ServeTarget t;
  t.env = std::make_unique<Point>();
  t.expert = std::make_unique<Toward>(&expert_begins);
  t.policy = std::make_unique<Toward>(&policy_begins);
  t.policy_name = "test policy";
  t.goal_offset = 0;
  cli::ServeSession s(std::move(t));
  const json spec = ask(s, R"({"cmd":"spec"})");
  EXPECT_EQ(spec["has_policy"], true);
  EXPECT_EQ(spec["policy"], "test policy");
  EXPECT_NE(ask(s, R"({"cmd":"policy"})")["error"].get<std::string>().find("before reset"), std::string::npos);
  const json obs = ask(s, R"({"cmd":"reset","seed":3})")["obs"];
  const json a = ask(s, R"({"cmd":"policy"})");
  EXPECT_EQ(a["ok"], true);
  EXPECT_EQ(a["action"][0].get<double>(), -obs[0].get<double>());
  EXPECT_EQ(policy_begins, 1);
  ask(s, R"({"cmd":"set_state","qpos":[0.1,0.2],"qvel":[0,0]})");
  EXPECT_EQ(policy_begins, 2);
  ask(s, R"({"cmd":"reset"})");
  EXPECT_EQ(policy_begins, 3);
  EXPECT_EQ(expert_begins, 3);
  // Without --checkpoint the command is an error reply naming the flag.
  auto plain = make_session();
  ask(plain, R"({"cmd":"reset"})");
  EXPECT_NE(ask(plain, R"({"cmd":"policy"})")["error"].get<std::string>().find("--checkpoint"), std::string::npos);
  EXPECT_EQ(ask(plain, R"({"cmd":"spec"})")["has_policy"], false);
}

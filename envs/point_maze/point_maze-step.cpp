module;
#include <algorithm>
#include <cmath>
#include <memory>
#include <span>
module mimic.envs.point_maze;
import :scratch;
import mimic.core;
import mimic.envs.api;
import mimic.physics.box2d;

namespace mimic::envs::point_maze {

namespace box2d = physics::box2d;

std::unique_ptr<Workspace> PointMazeEnv::make_workspace() const { return std::make_unique<Scratch>(); }

void PointMazeEnv::step(EnvData& data, std::span<const double> actions) const {
  flag_nonfinite_actions(spec_, data, actions);
  Scratch& scratch = *static_cast<Scratch*>(workspace(data));
  worlds_->grow(scratch, data.n_envs);
  const std::size_t n_goals = maze_.goal_candidates().size();
  for (int i = 0; i < data.n_envs; ++i) {
    if (data.invalid[i]) continue;  // finish_step: reward 0, terminated; the state is kept
    box2d::World& world = scratch.worlds[i];
    const box2d::BodyId ball = scratch.balls[i];
    // PointEnv.step: clip the action, clip qvel per component, then one mj_step with ctrl = a.
    const double ax = std::clamp(actions[2 * i], -1.0, 1.0);
    const double ay = std::clamp(actions[2 * i + 1], -1.0, 1.0);
    const box2d::BodyState in{{data.qpos[2 * i], data.qpos[2 * i + 1]},
                              {std::clamp(data.qvel[2 * i], -kVelocityLimit, kVelocityLimit),
                               std::clamp(data.qvel[2 * i + 1], -kVelocityLimit, kVelocityLimit)}};
    world.set_state(ball, in);
    world.apply_force(ball, {kGear * ax, kGear * ay});
    world.step();
    const box2d::BodyState out = world.state(ball);
    data.qpos[2 * i] = out.position.x;
    data.qpos[2 * i + 1] = out.position.y;
    data.qvel[2 * i] = out.velocity.x;
    data.qvel[2 * i + 1] = out.velocity.y;

    // The observation (with the goal as it was during the step), then reward and flags.
    write_obs(data, i);
    const double d = data.distance[i];
    const double sparse = d <= kGoalRadius ? 1.0 : 0.0, dense = std::exp(-d);
    data.reward_terms[2 * i] = sparse;
    data.reward_terms[2 * i + 1] = dense;
    const bool use_dense = !course_ && options_.reward_type == RewardType::dense;
    data.reward[i] = use_dense ? dense : sparse;
    data.terminated[i] = (!options_.continuing_task && data.success[i]) ? 1 : 0;

    // update_goal: a continuing task with reset_target draws a new goal (from the env's reset
    // stream, as np_random) until it is more than 0.45 away; the returned desired_goal stays stale.
    if (!course_ && options_.continuing_task && options_.reset_target && data.success[i] && n_goals > 1) {
      core::Rng rng = core::Rng::from_state(data.rng[i]);
      const double x = data.qpos[2 * i], y = data.qpos[2 * i + 1];
      Xy g{data.aux[2 * i], data.aux[2 * i + 1]};
      int draws = 0;
      while (std::sqrt((x - g.x) * (x - g.x) + (y - g.y) * (y - g.y)) <= kGoalRadius) {
        core::check(++draws < 100000, "PointMazeEnv: no goal candidate is further than 0.45 from the ball");
        g = draw_goal(rng, false);  // update_goal ignores the goal_cell option
      }
      data.aux[2 * i] = g.x;
      data.aux[2 * i + 1] = g.y;
      data.rng[i] = rng.state();
    }
  }
  finish_step(*this, data);
}

}  // namespace mimic::envs::point_maze

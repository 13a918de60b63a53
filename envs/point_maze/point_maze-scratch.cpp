module;
#include <utility>
#include <vector>
module mimic.envs.point_maze;
import :scratch;
import mimic.physics.box2d;

namespace mimic::envs::point_maze {

namespace box2d = physics::box2d;

WorldMaker::WorldMaker(const std::vector<std::vector<Xy>>& loops, bool walls) : walls_(walls) {
  for (const auto& loop : loops) {
    std::vector<box2d::Vec2> v;
    v.reserve(loop.size());
    for (const Xy& p : loop) v.push_back({p.x, p.y});
    loops_.push_back(std::move(v));
  }
}

void WorldMaker::grow(Scratch& s, int n_envs) const {
  while (static_cast<int>(s.worlds.size()) < n_envs) {
    box2d::World world;  // WorldDef defaults: dt 0.01, 8/3 iterations, no warm starting, no TOI
    if (walls_) {
      // Walls collide with category 2 (the ball); friction and restitution 0 (condim 1).
      const box2d::SurfaceDef surface{.friction = 0.0, .restitution = 0.0, .category = 0x0001, .mask = 0x0002};
      for (const auto& loop : loops_) world.add_static_loop(loop, surface);
    }
    box2d::CircleDef ball;
    ball.radius = kBallRadius;
    ball.density = kBallDensity;
    ball.linear_damping = kBallDamping;
    ball.friction = 0.0;
    ball.restitution = 0.0;
    ball.fixed_rotation = true;
    ball.allow_sleep = false;
    ball.category = 0x0002;
    ball.mask = 0x0001;
    s.balls.push_back(world.add_circle(ball));
    s.worlds.push_back(std::move(world));
  }
}

}  // namespace mimic::envs::point_maze

module;
#include <vector>
// Internal partition: the Box2D worlds an env steps on. They are a cache, not state: with warm
// starting off a Box2D step depends only on the ball's position and velocity, which every step
// writes from EnvData first. So EnvData stays a complete snapshot, copies of it step identically,
// and the Env holds nothing mutable: the worlds are the EnvData's workspace.
module mimic.envs.point_maze:scratch;
import :maze;
import mimic.envs.api;
import mimic.physics.box2d;

namespace mimic::envs::point_maze {

/// One world per env index, each holding the walls and one ball: an EnvData's workspace. Env i
/// of any batch always steps in a world of its own, so a batch is bitwise the same as its envs
/// run alone, and slices of a batch step alike on separate threads.
struct Scratch final : Workspace {
  std::vector<physics::box2d::World> worlds;  // (n_envs)
  std::vector<physics::box2d::BodyId> balls;  // (n_envs)
};

/// Builds the worlds of a Scratch from the maze's wall loops (immutable after construction).
class WorldMaker {
 public:
  WorldMaker(const std::vector<std::vector<Xy>>& loops, bool walls);

  /// Adds worlds to `s` until it has `n_envs` (only on the first step of an EnvData: later
  /// steps allocate nothing).
  void grow(Scratch& s, int n_envs) const;

 private:
  std::vector<std::vector<physics::box2d::Vec2>> loops_;
  bool walls_ = true;
};

}  // namespace mimic::envs::point_maze

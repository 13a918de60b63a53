module;
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>
// Internal partition: the Box2D worlds an env steps on. They are a cache, not state: with warm
// starting off a Box2D step depends only on the ball's position and velocity, which every step
// writes from EnvData first. So EnvData stays a complete snapshot, copies of it step identically,
// and the Env stays immutable from the caller's side.
module mimic.envs.point_maze:scratch;
import :maze;
import mimic.physics.box2d;

namespace mimic::envs::point_maze {

/// One world per env index, each holding the walls and one ball. Env i of any batch always
/// steps in a world of its own, so a batch is bitwise the same as its envs run alone.
struct Scratch {
  std::vector<physics::box2d::World> worlds;  // (n_envs)
  std::vector<physics::box2d::BodyId> balls;  // (n_envs)
};

/// Hands a Scratch to each concurrent step() call: a lock-free slot for the usual
/// single-threaded case, a mutex-protected free list otherwise. Worlds are built on first use
/// (the only allocation); later steps allocate nothing.
class ScratchPool {
 public:
  ScratchPool(const std::vector<std::vector<Xy>>& loops, bool walls);
  ~ScratchPool();
  ScratchPool(const ScratchPool&) = delete;
  ScratchPool& operator=(const ScratchPool&) = delete;

  /// A Scratch with at least `n_envs` worlds, owned by the caller until release().
  Scratch* acquire(int n_envs);
  /// Returns a Scratch from acquire().
  void release(Scratch* scratch);

 private:
  void grow(Scratch& s, int n_envs) const;

  std::vector<std::vector<physics::box2d::Vec2>> loops_;
  bool walls_ = true;
  std::atomic<Scratch*> fast_{nullptr};
  std::mutex mutex_;
  std::vector<Scratch*> free_;                 // guarded by mutex_
  std::vector<std::unique_ptr<Scratch>> all_;  // guarded by mutex_; owns every Scratch
};

}  // namespace mimic::envs::point_maze

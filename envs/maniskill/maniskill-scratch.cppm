module;
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>
// Internal partition: the Bullet worlds the envs step in. They are a cache, not state: every
// control step writes the env's whole state into a world first (which drops all contacts and
// warm starts), so EnvData stays a complete snapshot, copies of it step identically, and one world
// serves every env of a batch in turn.
module mimic.envs.maniskill:scratch;
import mimic.physics.bullet;

namespace mimic::envs::maniskill {

/// A tabletop world with its one cube.
struct Scratch {
  physics::bullet::TabletopWorld world;
  physics::bullet::CubeId cube;
  explicit Scratch(const physics::bullet::TabletopDef& def) : world(def), cube(world.add_cube()) {}
};

/// Hands a Scratch to each concurrent step() call: a lock-free slot for the usual
/// single-threaded case, a mutex-protected free list otherwise. Worlds are built on first use
/// (the only allocation); later steps allocate nothing.
class ScratchPool {
 public:
  explicit ScratchPool(const physics::bullet::TabletopDef& def) : def_(def) {}
  ScratchPool(const ScratchPool&) = delete;
  ScratchPool& operator=(const ScratchPool&) = delete;

  /// A Scratch owned by the caller until release().
  Scratch* acquire();
  /// Returns a Scratch from acquire().
  void release(Scratch* scratch);

 private:
  physics::bullet::TabletopDef def_;
  std::atomic<Scratch*> fast_{nullptr};
  std::mutex mutex_;
  std::vector<Scratch*> free_;                 // guarded by mutex_
  std::vector<std::unique_ptr<Scratch>> all_;  // guarded by mutex_; owns every Scratch
};

}  // namespace mimic::envs::maniskill

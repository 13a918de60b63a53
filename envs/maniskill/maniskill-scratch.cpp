module;
#include <atomic>
#include <memory>
#include <mutex>
#include <vector>
module mimic.envs.maniskill;
import :scratch;
import mimic.physics.bullet;

namespace mimic::envs::maniskill {

Scratch* ScratchPool::acquire() {
  Scratch* s = fast_.exchange(nullptr, std::memory_order_acquire);
  if (s != nullptr) return s;
  std::lock_guard<std::mutex> lock(mutex_);
  if (!free_.empty()) {
    s = free_.back();
    free_.pop_back();
    return s;
  }
  all_.push_back(std::make_unique<Scratch>(def_));
  return all_.back().get();
}

void ScratchPool::release(Scratch* scratch) {
  Scratch* expected = nullptr;
  if (fast_.compare_exchange_strong(expected, scratch, std::memory_order_release)) return;
  std::lock_guard<std::mutex> lock(mutex_);
  free_.push_back(scratch);
}

}  // namespace mimic::envs::maniskill

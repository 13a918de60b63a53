module;
#include <memory>
#include <span>
#include <string>
module mimic.learners.diffusion;
import mimic.core;
import mimic.checkpoint;
import mimic.policies;

// A diffusion run's checkpoints use mimic.policies' diffusion format (diffusion_to_checkpoint), so
// every command that takes --checkpoint reads them through policies::from_checkpoint.
namespace mimic::learners::diffusion {

core::Expected<void> save_policy(const std::string& path, const policies::DiffusionPolicy& policy,
                                 std::span<const float> raw) {
  return checkpoint::write_checkpoint(path, policies::diffusion_to_checkpoint(policy, raw));
}

core::Expected<std::unique_ptr<policies::DiffusionPolicy>> load_policy(const std::string& path) {
  auto ck = checkpoint::read_checkpoint(path);
  if (!ck) return ck.error();
  auto p = policies::diffusion_from_checkpoint(*ck);
  if (!p) return p.error().with_context("checkpoint " + path);
  return p;
}

}  // namespace mimic::learners::diffusion

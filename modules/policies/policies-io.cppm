module;
#include <map>
#include <memory>
#include <string>
export module mimic.policies:io;
import mimic.core;
import mimic.checkpoint;
import :spec;
import :policy;

export namespace mimic::policies {

/// The policy as a checkpoint (a DiffusionActor's is diffusion_to_checkpoint's): parameters under the handouts'
/// state_dict names (float32, PyTorch shapes), the architecture JSON (spec_to_json), and the normalisation statistics
/// as tensors "obs.mean", "obs.std", "action.mean", "action.std". Optimiser and RNG sections stay empty.
checkpoint::Checkpoint to_checkpoint(const Policy& policy, const std::map<std::string, std::string>& metadata = {});

/// Rebuilds a policy from a checkpoint: architecture → make_policy, then every parameter by name
/// with its shape checked; errors (ErrorCode::corrupt / mismatch) name the first bad entry. A
/// diffusion checkpoint (is_diffusion_checkpoint) comes back as a DiffusionActor.
core::Expected<std::unique_ptr<Policy>> from_checkpoint(const checkpoint::Checkpoint& ckpt);

/// Writes the policy atomically (temp file + rename); errors name the path.
core::Expected<void> save_policy(const std::string& path, const Policy& policy,
                                 const std::map<std::string, std::string>& metadata = {});

/// Reads and rebuilds a policy; a missing or corrupt file is one error naming the path as given and the cause.
core::Expected<std::unique_ptr<Policy>> load_policy(const std::string& path);

}  // namespace mimic::policies

module;
#include <memory>
#include <string>
#include <string_view>
#include <vector>
export module mimic.envs.registry:factory;
import :types;
import mimic.core;
import mimic.envs.api;

export namespace mimic::envs::registry {

/// Names of every env this build provides, in the registry's order. An env appears only once
/// its module is part of the build; there are no placeholder entries.
std::vector<std::string> env_names();

/// Metadata for `name`, or "unknown env 'X'; valid: ..." (invalid_argument).
core::Expected<EnvInfo> env_info(std::string_view name);

/// Builds the env registered as `name`. Errors: unknown name (listing the valid ones), an
/// unknown or malformed option.
core::Expected<std::unique_ptr<Env>> make_env(std::string_view name, const EnvOptions& options = {});

/// Builds the scripted expert of env `env_name` in `options.mode`, with optional Gaussian
/// action noise N(0, sigma^2) per component, env i drawing from a stream of the seed given to
/// Expert::prepare. Reacher's experts add it unclipped (the env clamps the control; rewards
/// see the noisy action); InvertedPendulum's LQR adds it before its +-3 clamp; experts without
/// their own noise option are wrapped by add_action_noise (clipped to the action box). Errors: unknown env,
/// unknown mode (listing the valid ones), an env without an expert, a negative or non-finite sigma.
core::Expected<std::unique_ptr<Expert>> make_expert(std::string_view env_name, const ExpertOptions& options = {},
                                                    const EnvOptions& env_options = {});

/// Wraps `inner` so every action gets N(0, sigma^2) per component and is then clipped to
/// [act_low, act_high] of `spec` (the Minari generation scripts' noise). sigma = 0 returns `inner`.
std::unique_ptr<Expert> add_action_noise(std::unique_ptr<Expert> inner, const EnvSpec& spec, double sigma);

}  // namespace mimic::envs::registry

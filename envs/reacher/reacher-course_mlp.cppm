module;
#include <memory>
#include <string>
export module mimic.envs.reacher:course_mlp;
import mimic.core;
import mimic.envs.api;

export namespace mimic::envs::reacher {

/// The course's interactive Reacher expert (docs/environments.md §5.5, `reacher-course-mlp`): the mean head
/// of an rlkit TanhGaussianPolicy, a = tanh(W2 relu(W1 relu(W0 o + b0) + b1) + b2), layers
/// 11 -> 256 -> 256 -> 2, evaluated in double. Weights come from an .npz with arrays fc0_weight,
/// fc0_bias, fc1_weight, fc1_bias, mean_weight, mean_bias ([out, in], as
/// tests/testdata/course/reacher_expert_policy.npz). A 10-D (v5) observation gets obs[10] = 0.
/// noise_std adds Gaussian action noise (env i's stream is Rng(seed).split(i)).
core::Expected<std::unique_ptr<Expert>> make_reacher_course_mlp(const std::string& npz_path, double noise_std = 0.0);

}  // namespace mimic::envs::reacher

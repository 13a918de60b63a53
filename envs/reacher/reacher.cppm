/// mimic.envs.reacher: Gymnasium Reacher (v5 default, v4 option) on a Bullet chain, its analytic
/// expert and the course's expert network.
export module mimic.envs.reacher;
export import :env;
export import :expert;
export import :npz;
export import :course_mlp;

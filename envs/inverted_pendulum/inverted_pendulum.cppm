/// mimic.envs.inverted_pendulum: Gymnasium InvertedPendulum (v5 default, v4 option) on a Bullet
/// cart-pole chain, and its LQR expert.
export module mimic.envs.inverted_pendulum;
export import :env;
export import :expert;

/// mimic.physics.bullet: fixed-base btMultiBody chains (mass matrix and bias forces) and the
/// MuJoCo-style joint model and RK4 integrator the Reacher and InvertedPendulum envs run on.
export module mimic.physics.bullet;
export import :chain;
export import :articulation;

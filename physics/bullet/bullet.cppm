/// mimic.physics.bullet: fixed-base btMultiBody chains (mass matrix and bias forces) and the
/// MuJoCo-style joint model and RK4 integrator the Reacher and InvertedPendulum envs run on; the
/// Franka Panda's kinematics, ManiSkill's IK and its tabletop scene with contacts.
export module mimic.physics.bullet;
export import :chain;
export import :articulation;
export import :pose;
export import :panda;
export import :panda_ik;
export import :tabletop;

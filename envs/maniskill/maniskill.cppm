/// mimic.envs.maniskill: ManiSkill 3's PushCube-v1 and PickCube-v1 with the Franka Panda on Bullet:
/// names and options, the Panda controllers, the tasks' evaluation, rewards and observations.
export module mimic.envs.maniskill;
export import :spec;
export import :controller;
export import :task;
export import :env;

/// mimic.envs.registry: env names -> env and expert factories, plus what the CLI, renderer and
/// serve protocol need to know about each env (family, goal layout, maze walls, expert modes).
export module mimic.envs.registry;
export import :types;
export import :factory;

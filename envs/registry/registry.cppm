/// mimic.envs.registry: env names -> env and expert factories, plus what the CLI, renderer and
/// serve protocol need to know about each env. Envs add themselves (:plugin); the registry
/// lists no env of its own.
export module mimic.envs.registry;
export import :types;
export import :factory;
export import :plugin;

/// mimic.learners.common: what every learner shares — the course's printed formats, success
/// statistics, typed configs with the course default tables, rollouts, the evaluation protocol
/// and the minibatch training loop.
export module mimic.learners.common;
export import :format;
export import :stats;
export import :config;
export import :keys;
export import :aliases;
export import :data;
export import :rollout;
export import :evaluate;
export import :trainer;

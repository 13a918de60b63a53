/// mimic.learners.common: what every learner shares — the course's printed formats, success
/// statistics, typed configs with the course default tables, the training loop pieces.
export module mimic.learners.common;
export import :format;
export import :stats;
export import :config;
export import :keys;
export import :aliases;

/// mimic.learners.common: what every learner shares — the course's printed formats, success
/// statistics, the training loop pieces.
export module mimic.learners.common;
export import :format;
export import :stats;
export import :config;

/// mimic.core: errors, assertions, the counter-based RNG, hashing and the deterministic thread pool every other
/// module uses.
export module mimic.core;
export import :error;
export import :check;
export import :rng;
export import :hash;
export import :threads;

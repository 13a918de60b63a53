/// mimic.policies: the one Policy interface (batched act, log_prob, training loss, save/load) and
/// its three classes — deterministic MLP, diagonal Gaussian MLP, autoregressive discretised.
export module mimic.policies;
export import :spec;
export import :policy;
export import :kinds;
export import :io;
export import :diffusion;

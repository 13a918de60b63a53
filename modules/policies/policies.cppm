/// mimic.policies: the one Policy interface (batched act, log_prob, training loss, save/load) and
/// its three classes — deterministic MLP, diagonal Gaussian MLP, autoregressive discretised — plus
/// the diffusion policy and its adaptor onto the same interface (DiffusionActor).
export module mimic.policies;
export import :spec;
export import :policy;
export import :kinds;
export import :io;
export import :diffusion;
export import :adaptor;

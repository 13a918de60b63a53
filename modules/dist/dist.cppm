/// mimic.dist: diagonal Gaussian (state-dependent log-std) and Categorical distributions over
/// batched raw float buffers: sampling, log-prob, entropy and fused NLL train paths, and the same on the autodiff tape.
export module mimic.dist;
export import :gaussian;
export import :categorical;
export import :tape;

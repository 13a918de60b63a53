/// mimic.dist: diagonal Gaussian (state-dependent log-std) and Categorical distributions over
/// batched raw float buffers: sampling, log-prob, entropy and fused NLL train paths.
export module mimic.dist;
export import :gaussian;
export import :categorical;

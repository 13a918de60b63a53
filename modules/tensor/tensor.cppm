/// mimic.tensor: row-major tensors, views, the GEMM kernel and the coarse kernels autodiff and nn build on.
export module mimic.tensor;
export import :gemm;

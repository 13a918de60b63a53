/// mimic.tensor: row-major tensors and views, the GEMM kernel, and the coarse kernels (elementwise,
/// reductions, layout, conv1d, group_norm) that autodiff and nn build on.
export module mimic.tensor;
export import :shape;
export import :view;
export import :gemm;
export import :ops;
export import :conv;

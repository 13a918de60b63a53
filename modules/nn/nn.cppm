/// mimic.nn: the ParamSet slab, PyTorch-default initialisation, llm.c-style fused kernels and the MLP
/// fast paths (train forward/backward, no-grad inference) the learners call, and tape-building layers.
export module mimic.nn;
export import :params;
export import :init;
export import :kernels;
export import :mlp;
export import :layers;

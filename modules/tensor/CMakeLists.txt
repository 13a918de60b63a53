mimic_module(NAME mimic.tensor
  INTERFACES tensor.cppm tensor-shape.cppm tensor-view.cppm tensor-gemm.cppm tensor-ops.cppm tensor-conv.cppm
    tensor-simd.cppm tensor-isa.cppm
  SOURCES tensor-shape.cpp tensor-gemm.cpp tensor-gemm_packed.cpp tensor-isa.cpp tensor-gemv.cpp tensor-gemm_naive.cpp tensor-ops.cpp tensor-layout.cpp tensor-conv.cpp tensor-norm.cpp
  DEPS mimic.core)

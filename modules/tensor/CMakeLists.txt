mimic_module(NAME mimic.tensor
  INTERFACES tensor.cppm tensor-gemm.cppm
  SOURCES tensor-gemm.cpp
  DEPS mimic.core)

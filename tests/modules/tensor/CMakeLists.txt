mimic_test(NAME test_tensor
  SOURCES test_gemm.cpp test_isa.cpp test_ops.cpp test_layout.cpp test_conv.cpp
  DEPS mimic.tensor mimic.core)
# GEMM throughput on the MLP shapes, against Eigen (Eigen appears here only as the yardstick).
if(COMMAND mimic_bench)
  mimic_bench(NAME tensor_gemm_bench SOURCES bench_gemm.cpp DEPS mimic.tensor mimic.core LIBS Eigen3::Eigen)
endif()

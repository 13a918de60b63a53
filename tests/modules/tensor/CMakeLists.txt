mimic_test(NAME test_tensor SOURCES test_gemm.cpp DEPS mimic.tensor mimic.core)

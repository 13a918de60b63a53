mimic_test(NAME test_checkpoint
  SOURCES test_tensor.cpp
  DEPS mimic.checkpoint mimic.core)

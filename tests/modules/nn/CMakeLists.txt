mimic_test(NAME test_nn SOURCES test_params.cpp test_mlp.cpp test_layers.cpp
  DEPS mimic.nn mimic.dist mimic.autodiff mimic.tensor mimic.core)

mimic_test(NAME test_nn SOURCES test_params.cpp test_mlp.cpp test_layers.cpp
  DEPS mimic.nn mimic.dist mimic.autodiff mimic.tensor mimic.core)
# Its own executable: it replaces the global operator new (allocation counting) and re-executes
# itself for the two-process determinism check.
mimic_test(NAME test_nn_train SOURCES test_train.cpp
  DEPS mimic.nn mimic.optim mimic.dist mimic.autodiff mimic.tensor mimic.core)

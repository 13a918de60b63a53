mimic_test(NAME test_nn SOURCES test_params.cpp test_mlp.cpp DEPS mimic.nn mimic.core)

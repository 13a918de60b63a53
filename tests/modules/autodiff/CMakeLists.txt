mimic_test(NAME test_autodiff SOURCES test_gradcheck.cpp test_tape.cpp DEPS mimic.autodiff mimic.tensor mimic.core)

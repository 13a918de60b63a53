mimic_test(NAME test_dist SOURCES test_gaussian.cpp test_categorical.cpp DEPS mimic.dist mimic.core)

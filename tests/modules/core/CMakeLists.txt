mimic_test(NAME test_core SOURCES test_error.cpp test_check.cpp test_rng.cpp test_hash.cpp test_threads.cpp DEPS mimic.core)

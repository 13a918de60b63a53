mimic_test(NAME test_policies SOURCES test_policies.cpp test_autoregressive.cpp DEPS mimic.policies)

mimic_test(NAME test_envs_registry SOURCES test_registry.cpp DEPS mimic.envs.registry mimic.envs.api mimic.core)

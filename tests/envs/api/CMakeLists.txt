mimic_test(NAME test_envs_api SOURCES test_api.cpp DEPS mimic.envs.api)

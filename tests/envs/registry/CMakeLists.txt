mimic_test(NAME test_envs_registry SOURCES test_registry.cpp DEPS mimic.envs.registry mimic.envs.api mimic.core)
# The env modules of this build that register names (REGISTER), so the test can check that every
# one of them reached the binary.
get_property(_registered GLOBAL PROPERTY MIMIC_REGISTERED_envs)
list(JOIN _registered "," _registered)
target_compile_definitions(test_envs_registry PRIVATE MIMIC_REGISTERED_ENVS="${_registered}")
mimic_test(NAME test_envs_registry_threads SOURCES test_threads.cpp DEPS mimic.envs.registry mimic.envs.api mimic.core)

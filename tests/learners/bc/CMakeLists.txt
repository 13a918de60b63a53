mimic_test(NAME test_learners_bc SOURCES test_bc.cpp DEPS mimic.learners.bc mimic.learners.common mimic.policies mimic.envs.api)

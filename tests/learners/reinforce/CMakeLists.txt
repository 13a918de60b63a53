mimic_test(NAME test_learners_reinforce SOURCES test_reinforce.cpp DEPS mimic.learners.reinforce mimic.learners.common mimic.policies mimic.envs.api)

mimic_test(NAME test_learners_dagger SOURCES test_dagger.cpp DEPS mimic.learners.dagger mimic.learners.common mimic.policies mimic.envs.api)

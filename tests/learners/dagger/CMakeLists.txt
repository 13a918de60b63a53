mimic_test(NAME test_learners_dagger SOURCES test_dagger.cpp DEPS mimic.learners.dagger mimic.learners.common mimic.policies mimic.envs.api)
# The issue's learning table: runs the mimic binary (ctest label learning).
if(TARGET mimic)
  mimic_test(NAME test_learning_dagger SOURCES test_learning_dagger.cpp LABELS learning)
  add_dependencies(test_learning_dagger mimic)
endif()

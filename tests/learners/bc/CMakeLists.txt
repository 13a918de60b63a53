mimic_test(NAME test_learners_bc SOURCES test_bc.cpp DEPS mimic.learners.bc mimic.learners.common mimic.policies mimic.envs.api)
# The issue's learning table: runs the mimic binary (ctest label learning).
if(TARGET mimic)
  mimic_test(NAME test_learning_bc SOURCES test_learning_bc.cpp LABELS learning)
  add_dependencies(test_learning_bc mimic)
endif()

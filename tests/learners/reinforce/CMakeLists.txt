mimic_test(NAME test_learners_reinforce SOURCES test_reinforce.cpp DEPS mimic.learners.reinforce mimic.learners.common mimic.policies mimic.envs.api)
# The issue's learning table: runs the mimic binary (ctest label learning).
if(TARGET mimic)
  mimic_test(NAME test_learning_reinforce SOURCES test_learning_pg.cpp LABELS learning)
  add_dependencies(test_learning_reinforce mimic)
endif()

mimic_test(NAME test_learners_common SOURCES test_format.cpp test_stats.cpp test_config.cpp test_aliases.cpp
  test_loops.cpp DEPS mimic.learners.common mimic.envs.api mimic.optim mimic.policies)
mimic_test(NAME test_learners_carry_over SOURCES test_carry_over.cpp
  DEPS mimic.learners.common mimic.envs.api mimic.envs.point_maze)

mimic_test(NAME test_envs_reacher_golden
  SOURCES test_reacher_golden.cpp test_reacher_course.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.reacher
  LABELS golden)
mimic_test(NAME test_envs_reacher
  SOURCES test_reacher_env.cpp test_reacher_expert.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.reacher)

mimic_test(NAME test_envs_maniskill
  SOURCES test_maniskill_env.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.maniskill mimic.physics.bullet)
mimic_test(NAME test_envs_maniskill_alloc
  SOURCES test_maniskill_alloc.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.maniskill)
mimic_test(NAME test_envs_maniskill_golden
  SOURCES test_maniskill_golden.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.maniskill mimic.physics.bullet
  LABELS golden)

mimic_test(NAME test_envs_inverted_pendulum_golden
  SOURCES test_pendulum_golden.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.inverted_pendulum
  LABELS golden)
mimic_test(NAME test_envs_inverted_pendulum
  SOURCES test_pendulum_env.cpp test_pendulum_expert.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.inverted_pendulum)

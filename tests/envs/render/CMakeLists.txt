mimic_test(NAME test_envs_render
  SOURCES test_draw.cpp test_sink.cpp
  DEPS mimic.envs.render mimic.envs.registry mimic.envs.api mimic.core)

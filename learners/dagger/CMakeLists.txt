mimic_module(NAME mimic.learners.dagger
  INTERFACES dagger.cppm
  SOURCES dagger.cpp
  DEPS mimic.core mimic.envs.api mimic.optim mimic.policies mimic.learners.common)

mimic_module(NAME mimic.learners.reinforce
  INTERFACES reinforce.cppm
  SOURCES reinforce.cpp
  DEPS mimic.core mimic.envs.api mimic.optim mimic.policies mimic.learners.common)

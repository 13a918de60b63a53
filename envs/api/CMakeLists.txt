mimic_module(NAME mimic.envs.api
  INTERFACES api.cppm
  SOURCES api.cpp
  DEPS mimic.core)

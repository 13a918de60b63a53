mimic_module(NAME mimic.learners.bc
  INTERFACES bc.cppm
  SOURCES bc.cpp
  DEPS mimic.core mimic.optim mimic.policies mimic.learners.common)
